#include "pneushield/design/ride_target.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>

#include "pneushield/config/json_reader.hpp"
#include "pneushield/core/enum_names.hpp"
#include "pneushield/core/error.hpp"

namespace pneushield {
namespace {

constexpr EnumName<RideQuantity> kQuantityNames[] = {{RideQuantity::kSperlingLateral, "sperling_lateral"},
                                                     {RideQuantity::kSperlingVertical, "sperling_vertical"},
                                                     {RideQuantity::kRmsAx, "rms_ax"},
                                                     {RideQuantity::kRmsAy, "rms_ay"},
                                                     {RideQuantity::kRmsAz, "rms_az"}};
constexpr EnumName<RideCombine> kCombineNames[] = {{RideCombine::kMax, "max"}, {RideCombine::kSum, "sum"}};
constexpr EnumName<RideSpeedReduction> kReductionNames[] = {{RideSpeedReduction::kMax, "max"},
                                                            {RideSpeedReduction::kMean, "mean"}};

const KeyTable<RideTarget>& RideKeys() {
  using S = RideTarget;
  static const KeyTable<S> table(
      "design.target.ride",
      {CustomKey<S>("kind", "–", "(required)", "`ride`",
                    "the ride form of the target: the train of the top-level `vehicle` section at `analysis.speeds_km_h` "
                    "(without `kind`: the files, maxwell or table form)"),
       CustomKey<S>("objective", "–", "(required)", "see `design.target.objective`", "the ride indices to minimise"),
       CustomKey<S>("constraints", "–", "–", "see `design.target.constraints`",
                    "stroke, joint stiffness and space (off unless given); `design.constraints` applies as well"),
       CustomKey<S>("search_grid", "–", "–", "see `design.target.search_grid`",
                    "the frequency grid of the search; the returned design is re-evaluated on the analysis grid"),
       BoolKey("verify_time_domain", &S::verification,
               "run the time domain (`analysis.time_domain`, nonlinear windshield) for the optimum, the traditional "
               "windshield, the `vehicle.intercar.windshield` given and the inter-car dampers: ride_verification.csv"),
       IntegerKey("map_points", &S::map_points, Within(0, 50, false, false),
                  "points per axis of the ride map over orifice diameter x auxiliary volume at the returned count "
                  "(ride_map.csv, plots/ride_map.svg); 0 = none"),
       CustomKey<S>("robust", "–", "–", "see `design.target.robust`",
                    "the robust objective: a quantile of J over samples of a fit's parameters (off unless given)")});
  return table;
}

const KeyTable<RideRobust>& RobustKeys() {
  using S = RideRobust;
  static const KeyTable<S> table(
      "design.target.robust",
      {StringKey("fit_result", &S::fit_result, {}, "",
                 "a fit run's fit.json (its config.resolved.json beside it gives the fit's model); relative to the "
                 "working directory, like data.files. Give this or fit_experiment"),
       StringKey("fit_experiment", &S::fit_experiment, {}, "",
                 "a fit config, run first in-process; relative to the working directory. Give this or fit_result"),
       IntegerKey("samples", &S::samples, AtLeast(1.0),
                  "Latin-hypercube samples of the fitted coordinates in the fit's covariance (as the uncertainty job "
                  "draws them), the same for every design; each design costs this many ride evaluations"),
       SeedKey("seed", &S::seed, "seeds the Latin hypercube (the same samples on every platform)"),
       NumberKey("quantile", &S::quantile, "–", Within(0.0, 1.0, false, false, "must lie in [0, 1]"),
                 "the design's objective is this quantile of J over the samples (linear between order statistics; "
                 "1 = the worst sample)")});
  return table;
}

const KeyTable<RideTarget>& ObjectiveKeys() {
  using S = RideTarget;
  static const KeyTable<S> table(
      "design.target.objective",
      {EnumKey("combine", &S::combine, {RideCombine::kMax, RideCombine::kSum}, "combination",
               "J = max or sum over the terms of weight * value / reference"),
       EnumKey("over_speeds", &S::over_speeds, {RideSpeedReduction::kMax, RideSpeedReduction::kMean}, "reduction",
               "each term's value over analysis.speeds_km_h: the largest or the mean"),
       CustomKey<S>("terms", "–", "(required)", "a non-empty array, see `design.target.objective.terms`",
                    "the ride indices of the objective")});
  return table;
}

const KeyTable<RideTerm>& TermKeys() {
  using S = RideTerm;
  static const KeyTable<S> table(
      "design.target.objective.terms",
      {StringKey("car", &S::car, {}, "",
                 "a car label of the train (`M2`), a car type (`motor`, `trailer`: the worst of the cars of that type) "
                 "or `any` (the worst car)")
           .Allowed("a car label, `motor`, `trailer` or `any`"),
       EnumKey("quantity", &S::quantity,
               {RideQuantity::kSperlingLateral, RideQuantity::kSperlingVertical, RideQuantity::kRmsAx,
                RideQuantity::kRmsAy, RideQuantity::kRmsAz},
               "quantity",
               "the car's floor-centre Sperling index W (lateral, vertical) or RMS acceleration (m/s², over the "
               "frequency grid) from the frequency domain"),
       NumberKey("weight", &S::weight, "–", Positive("must be > 0 and finite"), "the term's weight"),
       NumberKey("reference", &S::reference, "quantity's unit", Positive("must be > 0 and finite"),
                 "the term's normaliser: the term is weight * value / reference")});
  return table;
}

const KeyTable<RideConstraints>& ConstraintKeys() {
  using S = RideConstraints;
  static const KeyTable<S> table(
      "design.target.constraints",
      {NumberKey("max_stroke_m", &S::max_stroke_m, "m", Positive(),
                 "the bellow's travel: every subunit's stroke amplitude sqrt(2) sigma (frequency domain, every joint "
                 "and speed) stays below it")
           .Default("off"),
       NumberKey("min_k_storage_N_per_m", &S::min_k_storage_N_per_m, "N/m", AtLeast(0.0),
                 "the windshield's K' over `design.band_Hz` at `design.amplitudes_m` (the characterize machinery) stays "
                 "above it: the joint must stay a joint")
           .Default("0 (off)"),
       NumberKey("max_k_storage_N_per_m", &S::max_k_storage_N_per_m, "N/m", Positive(), "and below it").Default("off"),
       NumberKey("max_total_aux_volume_m3", &S::max_total_aux_volume_m3, "m³", Positive(),
                 "the space of the auxiliary chambers: N * aux_volume_m3")
           .Default("off")});
  return table;
}

const KeyTable<RideSearchGrid>& GridKeys() {
  using S = RideSearchGrid;
  static const KeyTable<S> table(
      "design.target.search_grid",
      {NumberKey("f_min_Hz", &S::f_min_Hz, "Hz", Positive(), "lower end of the search's frequency grid"),
       NumberKey("f_max_Hz", &S::f_max_Hz, "Hz", AnyValue(), "upper end of the search's frequency grid")
           .Allowed("must exceed f_min_Hz"),
       NumberKey("df_Hz", &S::df_Hz, "Hz", Positive(), "step; more than 1e5 points is refused")});
  return table;
}

}  // namespace

std::string ToString(RideQuantity quantity) { return EnumToString(kQuantityNames, quantity); }
std::string ToString(RideCombine combine) { return EnumToString(kCombineNames, combine); }
std::string ToString(RideSpeedReduction reduction) { return EnumToString(kReductionNames, reduction); }

bool IsRideTarget(const nlohmann::json& target) { return target.is_object() && target.contains("kind"); }

RideTarget ParseRideTarget(const nlohmann::json& section, const std::string& path) {
  ObjectReader r(section, path);
  RideTarget t;
  t.path = path;
  const std::string kind = r.RequiredString("kind");
  if (kind != "ride") r.Fail("kind", kind, "unknown target kind (valid: ride; or no kind with files, maxwell or table)");
  RideKeys().Read(r, &t);
  RideKeys().Check(r, t);
  {
    ObjectReader o(r.Raw("objective"), r.PathOf("objective"));
    ObjectiveKeys().Read(o, &t);
    const nlohmann::json& terms = o.Raw("terms");
    ObjectiveKeys().Finish(o, t);
    ObjectiveKeys().Check(o, t);
    if (!terms.is_array() || terms.empty()) o.Fail("terms", terms, "must be a non-empty array of {car, quantity, weight, reference}");
    for (std::size_t i = 0; i < terms.size(); ++i) {
      ObjectReader term(terms[i], o.PathOf("terms") + "[" + std::to_string(i) + "]");
      t.terms.push_back(TermKeys().Parse(term, RideTerm{}));
    }
  }
  if (auto c = r.Object("constraints")) {
    t.constraints = ConstraintKeys().Parse(*c, t.constraints);
    if (!(t.constraints.max_k_storage_N_per_m > t.constraints.min_k_storage_N_per_m))
      c->Fail("max_k_storage_N_per_m", t.constraints.max_k_storage_N_per_m, "must exceed min_k_storage_N_per_m");
  }
  if (auto g = r.Object("search_grid")) {
    t.search_grid = GridKeys().Parse(*g, t.search_grid);
    if (!(t.search_grid.f_max_Hz > t.search_grid.f_min_Hz)) g->Fail("f_max_Hz", t.search_grid.f_max_Hz, "must exceed f_min_Hz");
    if ((t.search_grid.f_max_Hz - t.search_grid.f_min_Hz) / t.search_grid.df_Hz > 1e5)
      g->Fail("df_Hz", t.search_grid.df_Hz, "more than 1e5 grid points");
  }
  if (auto robust = r.Object("robust")) {
    RideRobust b = RobustKeys().Parse(*robust, RideRobust{});
    if (b.fit_result.empty() == b.fit_experiment.empty())
      robust->Fail(b.fit_result.empty() ? "fit_result" : "fit_experiment", b.fit_result.empty() ? "" : b.fit_experiment,
                   "give exactly one of fit_result (a fit.json) and fit_experiment (a fit config)");
    const std::string key = b.fit_result.empty() ? "fit_experiment" : "fit_result";
    std::string& file = b.fit_result.empty() ? b.fit_experiment : b.fit_result;
    if (!std::filesystem::is_regular_file(file)) robust->Fail(key, file, "no such file");
    file = std::filesystem::absolute(file).lexically_normal().string();
    t.robust = b;
  }
  RideKeys().Finish(r, t);
  return t;
}

nlohmann::json RideTarget::ToJson() const {
  nlohmann::json j = RideKeys().ToJson(*this);
  j["kind"] = "ride";
  nlohmann::json objective = ObjectiveKeys().ToJson(*this);
  objective["terms"] = nlohmann::json::array();
  for (const RideTerm& term : terms) objective["terms"].push_back(TermKeys().ToJson(term));
  j["objective"] = objective;
  nlohmann::json c = ConstraintKeys().ToJson(constraints);
  // A constraint that is off (infinite) is left out, as in design.constraints.
  for (const char* key : {"max_stroke_m", "max_k_storage_N_per_m", "max_total_aux_volume_m3"})
    if (!std::isfinite(c[key].get<double>())) c.erase(key);
  j["constraints"] = c;
  j["search_grid"] = GridKeys().ToJson(search_grid);
  if (robust) {
    nlohmann::json b = RobustKeys().ToJson(*robust);
    if (robust->fit_result.empty()) b.erase("fit_result");
    if (robust->fit_experiment.empty()) b.erase("fit_experiment");
    j["robust"] = b;
  }
  return j;
}

std::vector<double> RideTarget::ReduceOverSpeeds(const std::vector<std::vector<double>>& values) const {
  PNEUSHIELD_CHECK(values.size() == terms.size());
  std::vector<double> out;
  for (const std::vector<double>& per_speed : values) {
    PNEUSHIELD_CHECK(!per_speed.empty());
    double q = over_speeds == RideSpeedReduction::kMax ? -std::numeric_limits<double>::infinity() : 0.0;
    for (double v : per_speed) q = over_speeds == RideSpeedReduction::kMax ? std::max(q, v) : q + v;
    if (over_speeds == RideSpeedReduction::kMean) q /= static_cast<double>(per_speed.size());
    out.push_back(q);
  }
  return out;
}

double RideTarget::Combine(const std::vector<double>& reduced) const {
  PNEUSHIELD_CHECK(reduced.size() == terms.size() && !terms.empty());
  double j = combine == RideCombine::kMax ? -std::numeric_limits<double>::infinity() : 0.0;
  for (std::size_t t = 0; t < terms.size(); ++t) {
    const double term = terms[t].weight * reduced[t] / terms[t].reference;
    j = combine == RideCombine::kMax ? std::max(j, term) : j + term;
  }
  return j;
}

std::vector<KeySectionDoc> RideTargetKeyDocs() {
  return {RideKeys().Docs(), ObjectiveKeys().Docs(), TermKeys().Docs(), ConstraintKeys().Docs(), GridKeys().Docs(),
          RobustKeys().Docs()};
}

}  // namespace pneushield
