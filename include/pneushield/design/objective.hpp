#pragma once
// How well one windshield matches a design target over the band: the objective that design (NLopt
// search) and explore (sweeps) both score points with, so the two never disagree.
//
// For a candidate (subunit count N, subunit parameters) the evaluator simulates the windshield in
// longitudinal mode (N identical subunits in parallel: one subunit PSS per condition, scaled by N) at
// every (amplitude, band frequency), ascending in frequency with warm starts, and compares with the
// target:
//   e_K,i = (K'_i - K'_target,i)/|K'_target,i|,   e_C,i = (C_eq,i - C_eq_target,i)/|C_eq_target,i|
//   relative_least_squares: J = sum_i (w_K e_K,i^2 + w_C e_C,i^2) / (M (w_K + w_C))   (M band points)
//   minimax:                J = max_i max(w_K |e_K,i|, w_C |e_C,i|) / max(w_K, w_C)
// so J is a weighted mean squared relative error, or (equal weights) the largest relative error.
// Constraints (each optional, +inf / 0 = off):
//   total volume N*(Va0 + Vb) <= max_total_volume_m3
//   min over the band of the lowest orifice pressure ratio >= min_pressure_ratio (r_c = 0.528 chokes)
//   max over the band of |Pa - Pb| <= max_pressure_swing_Pa
// Margins are signed, >= 0 when the constraint holds: limit - value (volume, swing), value - limit
// (ratio).
#include <limits>
#include <string>
#include <vector>

#include "pneushield/design/target.hpp"
#include "pneushield/model/windshield.hpp"
#include "pneushield/sim/periodic_steady_state.hpp"

namespace pneushield {

enum class ObjectiveKind { kRelativeLeastSquares, kMinimax };
// "relative_least_squares", "minimax"; InputError listing the valid names otherwise.
ObjectiveKind ObjectiveKindFromString(const std::string& name);
std::string ToString(ObjectiveKind kind);

struct ObjectiveWeights {
  double stiffness = 1.0;  // w_K
  double damping = 1.0;    // w_C
  bool IsValid(std::string* why) const;  // >= 0, not both 0; names design.weights.<key>
};

struct DesignConstraints {
  double max_total_volume_m3 = std::numeric_limits<double>::infinity();
  double min_pressure_ratio = 0.0;
  double max_pressure_swing_Pa = std::numeric_limits<double>::infinity();
  bool IsValid(std::string* why) const;  // names design.constraints.<key>
};

// Everything held fixed while designs are scored.
struct DesignProblem {
  std::vector<double> amplitudes_m;    // > 0
  std::vector<double> frequencies_Hz;  // ascending, > 0
  // Amplitude-major target values (DesignTargetValues::index), size amplitudes x frequencies.
  std::vector<double> target_k_storage_N_per_m, target_c_eq_Ns_per_m;
  ObjectiveKind objective = ObjectiveKind::kRelativeLeastSquares;
  ObjectiveWeights weights;
  DesignConstraints constraints;
  SolverOptions solver;
  bool IsValid(std::string* why) const;

  // Convenience: the band and values of an evaluated target.
  static DesignProblem FromTarget(const DesignTargetValues& target, ObjectiveKind objective,
                                  const ObjectiveWeights& weights, const DesignConstraints& constraints,
                                  const SolverOptions& solver);
};

struct ConstraintValues {
  double total_volume_m3 = 0.0;
  double min_pressure_ratio = 1.0;      // over all band conditions
  double max_pressure_swing_Pa = 0.0;   // over all band conditions
  double volume_margin_m3 = 0.0;        // max_total_volume_m3 - total_volume_m3
  double pressure_ratio_margin = 0.0;   // min_pressure_ratio - limit
  double pressure_swing_margin_Pa = 0.0;  // limit - max_pressure_swing_Pa
  bool feasible = true;                 // every margin >= 0
  // Sum of the relative violations (0 when feasible): volume and swing relative to their limits,
  // the ratio relative to its limit. Used by the optimiser's exact penalty.
  double relative_violation = 0.0;
};

struct DesignEvaluation {
  bool failed = false;          // a simulation failed or the parameters are invalid; objective is +inf
  std::string failure_message;  // first failure: "<condition>: <solver message>" or the rule broken
  double objective = std::numeric_limits<double>::infinity();
  // Per condition, amplitude-major like the target.
  std::vector<double> k_storage_N_per_m, c_eq_Ns_per_m;
  std::vector<double> stiffness_relative_error, damping_relative_error;  // signed e_K, e_C
  std::vector<double> min_pressure_ratio, max_pressure_swing_Pa;
  double worst_stiffness_relative_error = 0.0;  // max |e_K|
  double worst_damping_relative_error = 0.0;    // max |e_C|
  ConstraintValues constraints;
  long periods_integrated = 0;
  bool ok() const { return !failed; }
};

// Total gas volume of all subunits and both chambers at x = 0.
double TotalVolume(const WindshieldParams& params);

// Thread-safe and stateless after construction: one instance may score points from many threads.
class DesignEvaluator {
 public:
  explicit DesignEvaluator(DesignProblem problem);  // throws InputError when !problem.IsValid
  const DesignProblem& problem() const { return problem_; }

  // Scores one design (params.subunit_count and params.subunit; lateral positions are ignored, the
  // mode is longitudinal). Never throws for invalid parameters or numerical failure: the evaluation
  // is marked failed with the reason.
  DesignEvaluation Evaluate(const WindshieldParams& params) const;

  // The objective from given relative errors (exposed for tests and for explore's summaries).
  double Objective(const std::vector<double>& stiffness_relative_error,
                   const std::vector<double>& damping_relative_error) const;
  ConstraintValues Constraints(double total_volume_m3, double min_pressure_ratio, double max_pressure_swing_Pa) const;

 private:
  DesignProblem problem_;
};

}  // namespace pneushield
