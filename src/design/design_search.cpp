#include "pneushield/design/design_search.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>

#include "design/nlopt_stage_impl.hpp"
#include "pneushield/config/parameter_names.hpp"
#include "pneushield/core/error.hpp"
#include "pneushield/core/parallel_for.hpp"

namespace pneushield {
namespace {

bool Fail(std::string* why, const std::string& message) {
  if (why) *why = message;
  return false;
}

bool Listed(const std::vector<std::string>& names, const std::string& name) {
  return std::find(names.begin(), names.end(), name) != names.end();
}

// Unit box <-> physical, log scale.
double ToPhysical(const DesignVariable& v, double u) {
  if (u <= 0.0) return v.lower;
  if (u >= 1.0) return v.upper;
  return v.lower * std::exp(u * std::log(v.upper / v.lower));
}
double ToUnit(const DesignVariable& v, double x) {
  return std::min(1.0, std::max(0.0, std::log(x / v.lower) / std::log(v.upper / v.lower)));
}

// Record of one count's search: the best feasible point, the least violating one, and the best
// penalised one (where the polish starts).
struct SearchRecord {
  bool have_feasible = false, have_any = false;
  DesignEvaluation best_feasible, least_violating;
  std::vector<double> best_feasible_x, least_violating_x;
  double best_penalised = HUGE_VAL;
  std::vector<double> best_penalised_u;
  double largest_finite = 1.0;
  int evaluations = 0, failed = 0, infeasible = 0;
};

}  // namespace

const std::vector<std::string>& DesignVariableNames() {
  static const std::vector<std::string> names = {"orifice_diameter_m", "main_volume_m3", "aux_volume_m3",
                                                 "effective_area_m2", "charge_gauge_pressure_Pa"};
  return names;
}

const std::vector<std::string>& GlobalDesignAlgorithms() {
  static const std::vector<std::string> names = [] {
    std::vector<std::string> n = design_internal::GlobalAlgorithmNames();
    n.push_back("none");
    return n;
  }();
  return names;
}

const std::vector<std::string>& LocalDesignAlgorithms() {
  static const std::vector<std::string> names = [] {
    std::vector<std::string> n = design_internal::LocalAlgorithmNames();
    n.push_back("none");
    return n;
  }();
  return names;
}

bool DesignAlgorithmOptions::IsValid(std::string* why) const {
  const std::string p = "design.algorithm.";
  if (!Listed(GlobalDesignAlgorithms(), global_algorithm))
    return Fail(why, p + "global = \"" + global_algorithm + "\": unknown algorithm (valid: " +
                         Join(GlobalDesignAlgorithms()) + ")");
  if (!Listed(LocalDesignAlgorithms(), local_algorithm))
    return Fail(why, p + "local = \"" + local_algorithm + "\": unknown algorithm (valid: " +
                         Join(LocalDesignAlgorithms()) + ")");
  if ((global_algorithm == "GN_MLSL" || global_algorithm == "GN_MLSL_LDS") && local_algorithm == "none")
    return Fail(why, p + "local = \"none\": " + global_algorithm + " needs a local algorithm");
  if (global_algorithm == "none" && local_algorithm == "none")
    return Fail(why, p + "global = \"none\": with local = \"none\" nothing would be optimised");
  if (global_algorithm != "none" && global_evaluations < 1)
    return Fail(why, p + "global_evaluations = " + std::to_string(global_evaluations) + ": must be >= 1");
  if (local_algorithm != "none" && local_evaluations < 1)
    return Fail(why, p + "local_evaluations = " + std::to_string(local_evaluations) + ": must be >= 1");
  if (!(xtol_rel >= 0.0)) return Fail(why, p + "xtol_rel = " + FormatNumber(xtol_rel) + ": must be >= 0");
  if (!(ftol_rel >= 0.0)) return Fail(why, p + "ftol_rel = " + FormatNumber(ftol_rel) + ": must be >= 0");
  if (!(ftol_abs >= 0.0)) return Fail(why, p + "ftol_abs = " + FormatNumber(ftol_abs) + ": must be >= 0");
  if (!(stop_objective >= 0.0) || !std::isfinite(stop_objective))
    return Fail(why, p + "stop_objective = " + FormatNumber(stop_objective) + ": must be >= 0 and finite");
  if (!(local_initial_step > 0.0 && local_initial_step <= 0.5))
    return Fail(why, p + "local_initial_step = " + FormatNumber(local_initial_step) + ": must lie in (0, 0.5]");
  if (!(constraint_penalty > 0.0) || !std::isfinite(constraint_penalty))
    return Fail(why, p + "constraint_penalty = " + FormatNumber(constraint_penalty) + ": must be > 0 and finite");
  return true;
}

bool DesignStudy::IsValid(std::string* why) const {
  for (std::size_t i = 0; i < variables.size(); ++i) {
    const DesignVariable& v = variables[i];
    const std::string key = "design.variables." + v.name;
    if (!Listed(DesignVariableNames(), v.name))
      return Fail(why, key + ": unknown design variable (valid: " + Join(DesignVariableNames()) + ")");
    for (std::size_t j = 0; j < i; ++j)
      if (variables[j].name == v.name) return Fail(why, key + ": listed twice");
    const std::string bounds = "[" + FormatNumber(v.lower) + ", " + FormatNumber(v.upper) + "]";
    if (!std::isfinite(v.lower) || !std::isfinite(v.upper) || !(v.lower > 0.0))
      return Fail(why, key + " = " + bounds + ": bounds must be finite and > 0 (searched in log scale)");
    if (!(v.lower < v.upper))
      return Fail(why, key + " = " + bounds + ": lower bound must be below the upper bound");
  }
  if (min_subunit_count < 1 || max_subunit_count > 1000)
    return Fail(why, "design.subunit_count = [" + std::to_string(min_subunit_count) + ", " +
                         std::to_string(max_subunit_count) + "]: counts must lie in [1, 1000]");
  if (min_subunit_count > max_subunit_count)
    return Fail(why, "design.subunit_count = [" + std::to_string(min_subunit_count) + ", " +
                         std::to_string(max_subunit_count) + "]: empty range (min must be <= max)");
  if (!start.empty()) {
    if (start.size() != variables.size())
      return Fail(why, "design.start: " + std::to_string(start.size()) + " values for " +
                           std::to_string(variables.size()) + " variables");
    for (std::size_t i = 0; i < start.size(); ++i)
      if (!(start[i] >= variables[i].lower && start[i] <= variables[i].upper))
        return Fail(why, "design.start." + variables[i].name + " = " + FormatNumber(start[i]) +
                             ": must lie within the variable's bounds");
  }
  return algorithm.IsValid(why);
}

WindshieldParams ApplyDesignVariables(const WindshieldParams& base, const std::vector<DesignVariable>& variables,
                                      const std::vector<double>& values, int subunit_count) {
  PNEUSHIELD_CHECK(values.size() == variables.size());
  WindshieldParams p = base;
  p.subunit_lateral_positions_m.clear();
  p.subunit_count = subunit_count;
  for (std::size_t i = 0; i < variables.size(); ++i)
    SetWindshieldParameter(p, variables[i].name, values[i], "design.variables." + variables[i].name);
  return p;
}

CountDesign OptimizeSubunitCount(const DesignEvaluator& evaluator, const DesignStudy& study, int subunit_count) {
  return OptimizeSubunitCount([&evaluator](const WindshieldParams& p) { return evaluator.Evaluate(p); }, study,
                              subunit_count);
}

CountDesign OptimizeSubunitCount(const DesignScorer& evaluate, const DesignStudy& study, int subunit_count) {
  std::string why;
  if (!study.IsValid(&why)) throw InputError(why);
  const auto t0 = std::chrono::steady_clock::now();
  const DesignAlgorithmOptions& algo = study.algorithm;
  const std::size_t n = study.variables.size();
  CountDesign out;
  out.subunit_count = subunit_count;
  SearchRecord record;

  // Scores x (physical) and updates the record; returns the penalised value.
  auto score = [&](const std::vector<double>& x) -> double {
    ++record.evaluations;
    const WindshieldParams params = ApplyDesignVariables(study.base, study.variables, x, subunit_count);
    DesignEvaluation e = evaluate(params);
    if (e.failed) {
      ++record.failed;
      return 2.0 * std::max(1.0, record.largest_finite);
    }
    const double violation = e.constraints.relative_violation;
    const double penalised = e.objective + algo.constraint_penalty * violation;
    if (std::isfinite(penalised)) record.largest_finite = std::max(record.largest_finite, penalised);
    if (!e.constraints.feasible) ++record.infeasible;
    if (e.constraints.feasible) {
      if (!record.have_feasible || e.objective < record.best_feasible.objective) {
        record.have_feasible = true;
        record.best_feasible = e;
        record.best_feasible_x = x;
      }
    } else if (!record.have_feasible &&
               (!record.have_any || violation < record.least_violating.constraints.relative_violation ||
                (violation == record.least_violating.constraints.relative_violation &&
                 e.objective < record.least_violating.objective))) {
      record.least_violating = e;
      record.least_violating_x = x;
    }
    record.have_any = true;
    return penalised;
  };

  if (n == 0) {
    score({});
  } else {
    std::vector<double> u0(n, 0.5);
    if (!study.start.empty())
      for (std::size_t i = 0; i < n; ++i) u0[i] = ToUnit(study.variables[i], study.start[i]);
    auto unit_objective = [&](const std::vector<double>& u) -> double {
      std::vector<double> x(n);
      for (std::size_t i = 0; i < n; ++i) x[i] = ToPhysical(study.variables[i], u[i]);
      const double f = score(x);
      if (f < record.best_penalised) {
        record.best_penalised = f;
        record.best_penalised_u = u;
      }
      return f;
    };
    const std::uint64_t seed = algo.seed + static_cast<std::uint64_t>(subunit_count);
    bool stopped = false;  // stop_objective reached
    if (algo.global_algorithm != "none") {
      design_internal::StageSettings s;
      s.algorithm = algo.global_algorithm;
      s.local_algorithm = algo.local_algorithm;
      s.max_evaluations = algo.global_evaluations;
      s.xtol_rel = 0.0;  // DIRECT-type searches run on their budget
      s.stop_value = algo.stop_objective > 0.0 ? algo.stop_objective : -HUGE_VAL;
      s.seed = seed;
      const auto r = design_internal::RunNloptStage(s, unit_objective, u0);
      out.stages.push_back({s.algorithm, r.status, r.evaluations});
      out.roundoff_limited = out.roundoff_limited || r.roundoff_limited;
      stopped = r.status == "stopval_reached";
    }
    if (algo.local_algorithm != "none" && !stopped) {
      design_internal::StageSettings s;
      s.algorithm = algo.local_algorithm;
      s.max_evaluations = algo.local_evaluations;
      s.xtol_rel = algo.xtol_rel;
      s.ftol_rel = algo.ftol_rel;
      s.ftol_abs = algo.ftol_abs;
      s.stop_value = algo.stop_objective > 0.0 ? algo.stop_objective : -HUGE_VAL;
      s.seed = seed;
      const bool after_global = algo.global_algorithm != "none" && !record.best_penalised_u.empty();
      s.initial_step = after_global ? algo.local_initial_step : 0.25;
      std::vector<double> start = after_global ? record.best_penalised_u : u0;
      // Keep the initial simplex / trust region inside the box.
      for (double& u : start) u = std::min(1.0 - 1e-12, std::max(1e-12, u));
      const auto r = design_internal::RunNloptStage(s, unit_objective, start);
      out.stages.push_back({s.algorithm, r.status, r.evaluations});
      out.roundoff_limited = out.roundoff_limited || r.roundoff_limited;
    }
  }

  out.evaluations = record.evaluations;
  out.failed_evaluations = record.failed;
  out.infeasible_evaluations = record.infeasible;
  out.found = record.have_feasible || record.have_any;
  out.feasible = record.have_feasible;
  if (record.have_feasible) {
    out.variables = record.best_feasible_x;
    out.evaluation = std::move(record.best_feasible);
  } else if (record.have_any) {
    out.variables = record.least_violating_x;
    out.evaluation = std::move(record.least_violating);
  } else {
    // Every point failed: report the start, with the failure.
    out.variables.resize(n);
    for (std::size_t i = 0; i < n; ++i)
      out.variables[i] = study.start.empty() ? ToPhysical(study.variables[i], 0.5) : study.start[i];
    out.evaluation = evaluate(ApplyDesignVariables(study.base, study.variables, out.variables, subunit_count));
  }
  out.params = ApplyDesignVariables(study.base, study.variables, out.variables, subunit_count);
  for (std::size_t i = 0; i < n; ++i) {
    const double u = ToUnit(study.variables[i], out.variables[i]);
    if (u <= 1e-3) out.at_bounds.push_back(study.variables[i].name + " at lower bound");
    if (u >= 1.0 - 1e-3) out.at_bounds.push_back(study.variables[i].name + " at upper bound");
  }
  out.wall_time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return out;
}

DesignSearchResult RunDesignSearch(const DesignEvaluator& evaluator, const DesignStudy& study, int threads,
                                   const std::function<void(const CountDesign&)>& on_count_done) {
  return RunDesignSearch([&evaluator](const WindshieldParams& p) { return evaluator.Evaluate(p); }, study, threads,
                         on_count_done);
}

DesignSearchResult RunDesignSearch(const DesignScorer& scorer, const DesignStudy& study, int threads,
                                   const std::function<void(const CountDesign&)>& on_count_done) {
  std::string why;
  if (!study.IsValid(&why)) throw InputError(why);
  const auto t0 = std::chrono::steady_clock::now();
  DesignSearchResult result;
  const int counts = study.max_subunit_count - study.min_subunit_count + 1;
  result.by_count.resize(static_cast<std::size_t>(counts));
  // Each count writes only its own slot; which thread runs it does not change its result.
  ParallelFor(counts, threads, [&](int i) {
    const int count = study.min_subunit_count + i;
    CountDesign design = OptimizeSubunitCount(scorer, study, count);
    if (on_count_done) on_count_done(design);
    result.by_count[static_cast<std::size_t>(i)] = std::move(design);
  });
  for (std::size_t i = 0; i < result.by_count.size(); ++i) {
    const CountDesign& d = result.by_count[i];
    result.evaluations += d.evaluations;
    result.failed_evaluations += d.failed_evaluations;
    if (!d.feasible || d.evaluation.failed) continue;
    if (result.best < 0 || d.objective() < result.by_count[static_cast<std::size_t>(result.best)].objective())
      result.best = static_cast<int>(i);
  }
  result.wall_time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return result;
}

}  // namespace pneushield
