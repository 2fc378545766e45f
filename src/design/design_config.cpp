#include "pneushield/design/design_config.hpp"

#include <cmath>

#include "pneushield/config/json_reader.hpp"
#include "pneushield/config/key_table.hpp"
#include "pneushield/config/parameter_names.hpp"
#include "pneushield/core/error.hpp"

namespace pneushield {
namespace {

const KeyTable<DesignConfig>& DesignKeys() {
  using S = DesignConfig;
  static const KeyTable<S> table(
      "design",
      {CustomKey<S>("variables", "key units", "(required)",
                    "`{\"<name>\": [lo, hi]}`, 0 < lo < hi, from `" + Join(DesignVariableNames(), "`, `") + "`",
                    "continuous design variables; every other parameter from `windshield.subunit` (or `base_fit`)"),
       CustomKey<S>("subunit_count", "–", "`windshield.subunit_count`", "`[min, max]` (or one integer) in [1, 1000]",
                    "enumerated exactly; the counts run in parallel"),
       CustomKey<S>("target", "–", "(required)",
                    "`{\"files\": [...], \"force_sign\", \"amplitude_tolerance\" (0.15)}` measured damper CSVs "
                    "through the loops pipeline; `{\"maxwell\": {damper keys}}`; `{\"table\": [{\"frequency_Hz\", "
                    "\"k_storage_N_per_m\", \"c_eq_Ns_per_m\"[, \"amplitude_m\"]}]}`; or the ride form `{\"kind\": \"ride\", "
                    "...}` (see `design.target.ride`)",
                    "the response to match; interpolated in log K', log C_eq vs log f (monotone cubic), never "
                    "extrapolated; the ride form: the ride indices of the train of the `vehicle` section to minimise"),
       NumberArrayKey("amplitudes_m", &S::amplitudes_m, "m", Positive(), "stroke amplitudes of the target (at least one)"),
       CustomKey<S>("band_Hz", "Hz", "[0.5, 3]", "[lo, hi], 0 < lo < hi", "frequency band of the match"),
       IntegerKey("frequency_points", &S::frequency_points, Within(1, 200, false, false),
                  "log-spaced over the band, both ends included; 1 = the band's geometric centre sqrt(lo hi)"),
       EnumKey("objective", &S::objective, {ObjectiveKind::kRelativeLeastSquares, ObjectiveKind::kMinimax},
               "objective",
               "relative_least_squares: weighted mean squared relative error of K' and C_eq; minimax: largest "
               "relative error (non-smooth: polish it with LN_SBPLX or LN_NELDERMEAD)"),
       CustomKey<S>("weights", "–", "–", "see `design.weights`", "weights of the K' and C_eq errors"),
       CustomKey<S>("constraints", "–", "–", "see `design.constraints`", "feasibility limits (off unless given)"),
       NumberKey("target_tolerance", &S::target_tolerance, "–", Positive(),
                 "the target is met when the worst relative K' and C_eq errors over the band are both ≤ this"),
       CustomKey<S>("algorithm", "–", "–", "see `design.algorithm`", "the NLopt search"),
       CustomKey<S>("start", "key units", "geometric centre", "`{\"<name>\": value}` for every variable, within its bounds",
                    "start of a local-only search"),
       CustomKey<S>("base_fit", "path", "none", "a `fit.json` file",
                    "its `parameters.<name>.value` override the base subunit")});
  return table;
}

}  // namespace

const KeyTable<ObjectiveWeights>& ObjectiveWeightKeys() {
  using S = ObjectiveWeights;
  static const KeyTable<S> table(
      "design.weights",
      {NumberKey("stiffness", &S::stiffness, "–", AtLeast(0.0, "must be >= 0 and finite"), "w_K (not both 0)"),
       NumberKey("damping", &S::damping, "–", AtLeast(0.0, "must be >= 0 and finite"), "w_C (not both 0)")});
  return table;
}

namespace {

const KeyTable<DesignConstraints>& ConstraintKeys() {
  using S = DesignConstraints;
  static const KeyTable<S> table(
      "design.constraints",
      {NumberKey("max_total_volume_m3", &S::max_total_volume_m3, "m³", Positive(), "all subunits, both chambers")
           .Default("off"),
       NumberKey("min_pressure_ratio", &S::min_pressure_ratio, "–", Within(0.0, 1.0, false, true),
                 "keep the orifice out of choking over the band")
           .Default("0 (off)"),
       NumberKey("max_pressure_swing_Pa", &S::max_pressure_swing_Pa, "Pa", Positive(), "chamber pressure swing")
           .Default("off")});
  return table;
}

bool HasGlobalStage(const DesignAlgorithmOptions& o) { return o.global_algorithm != "none"; }
bool HasLocalStage(const DesignAlgorithmOptions& o) { return o.local_algorithm != "none"; }

const KeyTable<DesignAlgorithmOptions>& AlgorithmKeys() {
  using S = DesignAlgorithmOptions;
  static const KeyTable<S> table(
      "design.algorithm",
      {StringKey("global", &S::global_algorithm, {}, "", "global stage; `GN_MLSL` and `GN_MLSL_LDS` need a local one; not both `none`")
           .Allowed("`" + Join(GlobalDesignAlgorithms(), "`, `") + "`"),
       StringKey("local", &S::local_algorithm, {}, "", "local polish; polish `minimax` with `LN_SBPLX`")
           .Allowed("`" + Join(LocalDesignAlgorithms(), "`, `") + "`"),
       IntegerKey("global_evaluations", &S::global_evaluations, AtLeast(1), "per subunit count, with a global stage")
           .When(HasGlobalStage),
       IntegerKey("local_evaluations", &S::local_evaluations, AtLeast(1), "per subunit count, with a local stage")
           .When(HasLocalStage),
       SeedKey("seed", &S::seed, "count N runs with seed + N (RNG-based algorithms)"),
       NumberKey("xtol_rel", &S::xtol_rel, "–", AtLeast(0.0), "on the unit-box coordinates (local stage)"),
       NumberKey("ftol_rel", &S::ftol_rel, "–", AtLeast(0.0), "local stage"),
       NumberKey("ftol_abs", &S::ftol_abs, "–", AtLeast(0.0), "local stage, 0 = off"),
       NumberKey("stop_objective", &S::stop_objective, "–", AtLeast(0.0, "must be >= 0 and finite"),
                 "stop a count once the objective is ≤ this (0 = off)"),
       NumberKey("local_initial_step", &S::local_initial_step, "–", Within(0.0, 0.5, true, false),
                 "unit-box step of the polish after a global stage"),
       NumberKey("constraint_penalty", &S::constraint_penalty, "–", Positive("must be > 0 and finite"),
                 "mu of the exact penalty")});
  return table;
}

std::filesystem::path Resolve(const std::string& file, const std::filesystem::path& base_dir) {
  const std::filesystem::path p(file);
  if (p.is_absolute()) return p;
  return (base_dir.empty() ? std::filesystem::current_path() : base_dir) / p;
}

// fit.json: parameters.<name>.value for windshield subunit parameters.
void ApplyBaseFit(const std::string& key_path, const std::string& file, const std::filesystem::path& base_dir,
                  SubunitParams* subunit, std::vector<std::string>* names) {
  const nlohmann::json fit = ReadJsonFile(Resolve(file, base_dir));
  const std::string where = key_path + " = \"" + file + "\"";
  if (!fit.is_object() || !fit.contains("parameters") || !fit["parameters"].is_object())
    throw InputError(where + ": the file has no \"parameters\" object (expected a fit.json)");
  for (auto it = fit["parameters"].begin(); it != fit["parameters"].end(); ++it) {
    const std::string& name = it.key();
    const nlohmann::json& entry = it.value();
    double* field = SubunitParameter(*subunit, name);
    if (!field)
      throw InputError(where + ": parameters." + name + " is not a windshield subunit parameter (valid: " +
                       Join(SubunitParameterNames()) + ")");
    if (!entry.is_object() || !entry.contains("value") || !entry["value"].is_number() ||
        !std::isfinite(entry["value"].get<double>()))
      throw InputError(where + ": parameters." + name + ".value must be a finite number");
    *field = entry["value"].get<double>();
    names->push_back(name);
  }
  std::string why;
  if (!subunit->IsValid(&why)) throw InputError(where + ": " + why);
}

}  // namespace

std::vector<double> DesignConfig::BandFrequencies() const {
  return LogSpacedFrequencies(band_lo_Hz, band_hi_Hz, frequency_points);
}

std::vector<std::string> DesignConfig::DataFiles() const {
  std::vector<std::string> files = target.files;
  if (!base_fit.empty()) files.push_back(base_fit);
  return files;
}

nlohmann::json DesignConfig::Resolved() const {
  nlohmann::json j;
  nlohmann::json variables = nlohmann::json::object();
  for (const DesignVariable& v : study.variables) variables[v.name] = {v.lower, v.upper};
  j["variables"] = variables;
  j["subunit_count"] = {study.min_subunit_count, study.max_subunit_count};
  j["target"] = is_ride ? ride.ToJson() : target.ToJson();
  j["band_Hz"] = {band_lo_Hz, band_hi_Hz};
  j.update(DesignKeys().ToJson(*this));
  if (is_ride) {
    // The K'/C_eq match's keys do not apply to a ride target (and are refused there).
    for (const char* key : {"objective", "target_tolerance"}) j.erase(key);
  } else {
    j["weights"] = ObjectiveWeightKeys().ToJson(weights);
  }
  // A constraint that is off (infinite) is left out.
  nlohmann::json c = ConstraintKeys().ToJson(constraints);
  for (const char* key : {"max_total_volume_m3", "max_pressure_swing_Pa"})
    if (!std::isfinite(c[key].get<double>())) c.erase(key);
  j["constraints"] = c;
  j["algorithm"] = AlgorithmKeys().ToJson(study.algorithm);
  if (!study.start.empty()) {
    nlohmann::json start = nlohmann::json::object();
    for (std::size_t i = 0; i < study.start.size(); ++i) start[study.variables[i].name] = study.start[i];
    j["start"] = start;
  }
  if (!base_fit.empty()) j["base_fit"] = base_fit;
  return j;
}

DesignConfig ParseDesignConfig(const ExperimentConfig& config, const std::filesystem::path& base_dir) {
  if (config.design.is_null()) throw InputError("design: required section is missing for kind \"design\"");
  if (config.model != ModelFamily::kWindshield)
    throw InputError("model = \"" + ToString(config.model) + "\": kind \"design\" designs a windshield (model \"windshield\")");
  ObjectReader r(config.design, "design");
  DesignConfig d;
  d.solver = config.solver;
  d.study.base = config.windshield;
  d.study.base.subunit_lateral_positions_m.clear();

  if (r.Has("base_fit")) {
    d.base_fit = r.String("base_fit", "");
    if (d.base_fit.empty()) r.Fail("base_fit", d.base_fit, "must name a fit.json file");
    ApplyBaseFit(r.PathOf("base_fit"), d.base_fit, base_dir, &d.study.base.subunit, &d.base_fit_parameters);
  }

  // Variables: {"name": [lo, hi]}.
  if (r.Has("variables")) {
    const auto& vars = r.Raw("variables");
    if (!vars.is_object()) r.Fail("variables", vars, "must be an object {\"<name>\": [lo, hi]}");
    for (auto it = vars.begin(); it != vars.end(); ++it) {
      const std::string key = "design.variables." + it.key();
      const auto& b = it.value();
      if (std::find(DesignVariableNames().begin(), DesignVariableNames().end(), it.key()) ==
          DesignVariableNames().end())
        throw InputError(key + ": unknown design variable (valid: " + Join(DesignVariableNames()) + ")");
      if (!b.is_array() || b.size() != 2 || !b[0].is_number() || !b[1].is_number())
        throw InputError(key + " = " + DescribeJson(b) + ": must be [lower, upper]");
      d.study.variables.push_back({it.key(), b[0].get<double>(), b[1].get<double>()});
    }
  }

  // Subunit count range.
  if (r.Has("subunit_count")) {
    const auto& c = r.Raw("subunit_count");
    auto integer = [&](const nlohmann::json& v) {
      if (!v.is_number() || v.get<double>() != std::floor(v.get<double>()) || std::abs(v.get<double>()) > 1e6)
        r.Fail("subunit_count", c, "must be an integer or [min, max] integers");
      return static_cast<int>(v.get<double>());
    };
    if (c.is_number()) {
      d.study.min_subunit_count = d.study.max_subunit_count = integer(c);
    } else if (c.is_array() && c.size() == 2) {
      d.study.min_subunit_count = integer(c[0]);
      d.study.max_subunit_count = integer(c[1]);
    } else {
      r.Fail("subunit_count", c, "must be an integer or [min, max] integers");
    }
  } else {
    d.study.min_subunit_count = d.study.max_subunit_count = config.windshield.subunit_count;
  }

  DesignKeys().Read(r, &d);
  if (d.amplitudes_m.empty()) r.Fail("amplitudes_m", r.Raw("amplitudes_m"), "must list at least one amplitude");
  if (r.Has("band_Hz")) {
    const std::vector<double> band = r.NumberArray("band_Hz", {});
    if (band.size() != 2) r.Fail("band_Hz", r.Raw("band_Hz"), "must be [lo, hi] in Hz");
    if (!(band[0] > 0.0 && band[0] < band[1]))
      r.Fail("band_Hz", r.Raw("band_Hz"), "must satisfy 0 < lo < hi");
    d.band_lo_Hz = band[0];
    d.band_hi_Hz = band[1];
  }
  if (auto w = r.Object("weights")) d.weights = ObjectiveWeightKeys().Parse(*w, d.weights);
  std::string why;
  if (!d.weights.IsValid(&why)) throw InputError(why);
  if (auto c = r.Object("constraints")) d.constraints = ConstraintKeys().Parse(*c, d.constraints);
  if (!d.constraints.IsValid(&why)) throw InputError(why);
  if (auto a = r.Object("algorithm")) d.study.algorithm = AlgorithmKeys().Parse(*a, d.study.algorithm);
  if (auto s = r.Object("start")) {
    d.study.start.assign(d.study.variables.size(), 0.0);
    std::vector<bool> given(d.study.variables.size(), false);
    for (auto it = s->value().begin(); it != s->value().end(); ++it) {
      std::size_t i = 0;
      while (i < d.study.variables.size() && d.study.variables[i].name != it.key()) ++i;
      if (i == d.study.variables.size())
        throw InputError("design.start." + it.key() + ": not a design variable of design.variables");
      d.study.start[i] = s->Number(it.key(), 0.0);
      given[i] = true;
    }
    for (std::size_t i = 0; i < given.size(); ++i)
      if (!given[i]) throw InputError("design.start: missing " + d.study.variables[i].name + " (give all or none)");
    s->Finish();
  }
  DesignKeys().Check(r, d);
  if (!d.study.IsValid(&why)) throw InputError(why);
  // Every design inside the bounds must be a valid windshield (e.g. charge pressure, positive volumes).
  for (const DesignVariable& v : d.study.variables) {
    for (double value : {v.lower, v.upper}) {
      WindshieldParams p = ApplyDesignVariables(d.study.base, {v}, {value}, d.study.min_subunit_count);
      if (!p.IsValid(ExcitationMode::kLongitudinal, &why))
        throw InputError("design.variables." + v.name + " = [" + FormatNumber(v.lower) + ", " + FormatNumber(v.upper) +
                         "]: bound " + FormatNumber(value) + " gives an invalid windshield (" + why + ")");
    }
  }

  if (!r.Has("target")) throw InputError("design.target: required key is missing");
  if (IsRideTarget(r.Raw("target"))) {
    d.is_ride = true;
    d.ride = ParseRideTarget(r.Raw("target"), "design.target");
    for (const char* key : {"objective", "weights", "target_tolerance"})
      if (r.Has(key))
        throw InputError(std::string("design.") + key +
                         ": does not apply to design.target.kind = \"ride\" (its objective is design.target.objective)");
    if (config.vehicle.is_null())
      throw InputError("design.target.kind = \"ride\": needs the top-level `vehicle` section (the train the windshield "
                       "joins; `{}` for the default train)");
  } else {
    d.target = ParseDesignTarget(r.Raw("target"), "design.target", base_dir);
  }
  DesignKeys().Finish(r, d);
  return d;
}

std::vector<KeySectionDoc> DesignKeyDocs() {
  std::vector<KeySectionDoc> docs = {DesignKeys().Docs(), ObjectiveWeightKeys().Docs(), ConstraintKeys().Docs(),
                                     AlgorithmKeys().Docs()};
  for (KeySectionDoc& doc : RideTargetKeyDocs()) docs.push_back(std::move(doc));
  return docs;
}

}  // namespace pneushield
