#pragma once
// Design search: for every subunit count N in [min, max] (enumerated exactly, never relaxed), find
// the continuous design variables (orifice diameter, chamber volumes, ...) that minimise the design
// objective (design/objective.hpp) subject to the constraints. Counts run in parallel; each count's
// optimisation is sequential and seeded, so results are bit-identical whatever the thread count.
//
// Per count: a global NLopt stage (default GN_DIRECT_L) over the box, then a local polish (default
// LN_BOBYQA) from the best point found. Variables are searched in log scale, mapped to the unit box
// (u = log(x/lo)/log(hi/lo)), so an orifice range 0.5-5 mm and a volume range 0.1-10 L weigh alike.
//
// Constraints go in by an exact penalty, f = J + mu * (sum of relative violations), which has the
// constrained optimum as its unconstrained one for mu above the Lagrange multipliers (a kink, not a
// jump, at the boundary). The result is never NLopt's x but the best *feasible* point evaluated, so
// a returned design always meets its constraints; a count with no feasible point reports its least
// violating point, marked infeasible. A failed simulation (or an invalid parameter set) is a
// penalised point, f = 2*max(1, largest finite f seen so far), counted in failed_evaluations.
//
// Identifiability (why a target pins a unique design only for some choices of free variables): in the small-
// stroke (Zener) limit (README "Physics and numerics", "Small-signal (Zener) result"), scaling N -> s*N, Va0
// -> Va0/s, Vb -> Vb/s and the orifice area A -> A/s (d -> d/sqrt(s)) leaves K_hi = N n P0 Ae^2/Va0, K_lo and
// tau unchanged, so (N, Va0, Vb, d) with everything free has a one-parameter family of equal responses,
// broken only weakly by finite-stroke nonlinearity. Fixing Va0 (or Ae, or P0) lets K_hi pin N; then K_lo pins
// Vb and tau pins d.
#include <cstdint>
#include <functional>
#include <limits>
#include <string>
#include <vector>

#include "pneushield/design/objective.hpp"
#include "pneushield/model/windshield.hpp"

namespace pneushield {

// Subunit parameters that may be design variables (windshield.subunit keys).
const std::vector<std::string>& DesignVariableNames();

struct DesignVariable {
  std::string name;  // one of DesignVariableNames()
  double lower = 0.0, upper = 0.0;  // 0 < lower < upper
};

struct DesignAlgorithmOptions {
  std::string global_algorithm = "GN_DIRECT_L";  // or "none"
  std::string local_algorithm = "LN_BOBYQA";     // or "none"
  int global_evaluations = 120;                  // per subunit count
  int local_evaluations = 120;                   // per subunit count
  std::uint64_t seed = 1;                        // count N runs with seed + N (RNG-based algorithms)
  double xtol_rel = 1e-7;                        // on the unit-box coordinates (local stage)
  double ftol_rel = 1e-10;                       // local stage
  double ftol_abs = 0.0;                         // local stage, 0 = off
  double stop_objective = 0.0;                   // stop a count once J <= this (0 = off)
  double local_initial_step = 0.05;              // unit-box step of the polish after a global stage
  double constraint_penalty = 100.0;             // mu of the exact penalty
  bool IsValid(std::string* why) const;          // names design.algorithm.<key>
};
// Valid algorithm names (NLopt spelling) for design.algorithm.global / local.
const std::vector<std::string>& GlobalDesignAlgorithms();
const std::vector<std::string>& LocalDesignAlgorithms();

struct DesignStudy {
  WindshieldParams base;                    // every parameter that is not a variable
  std::vector<DesignVariable> variables;    // may be empty: counts are then only evaluated
  int min_subunit_count = 1, max_subunit_count = 1;
  DesignAlgorithmOptions algorithm;
  // Start of the local stage when there is no global stage (physical values, one per variable);
  // empty = the geometric centre of the bounds.
  std::vector<double> start;
  bool IsValid(std::string* why) const;
};

struct DesignStage {
  std::string algorithm;
  std::string status;  // lower-case NLopt result, e.g. "maxeval_reached", "xtol_reached", "roundoff_limited"
  int evaluations = 0;
};

struct CountDesign {
  int subunit_count = 0;
  bool found = false;     // some evaluation succeeded
  bool feasible = false;  // the reported design meets every constraint
  std::vector<double> variables;  // physical values, DesignStudy::variables order
  WindshieldParams params;        // the design (base with variables and count applied)
  DesignEvaluation evaluation;    // of the reported design
  int evaluations = 0, failed_evaluations = 0, infeasible_evaluations = 0;
  std::vector<DesignStage> stages;
  bool roundoff_limited = false;   // some stage stopped with NLopt's roundoff_limited (a status)
  std::vector<std::string> at_bounds;  // "<name> at lower bound" within 1e-3 of the unit box edge
  double wall_time_s = 0.0;
  double objective() const { return evaluation.objective; }
};

struct DesignSearchResult {
  std::vector<CountDesign> by_count;  // ascending subunit count
  int best = -1;                      // index of the lowest-objective feasible design; -1 if none
  long evaluations = 0, failed_evaluations = 0;
  double wall_time_s = 0.0;
};

// Base with the variables and count applied (lateral positions cleared: longitudinal design).
WindshieldParams ApplyDesignVariables(const WindshieldParams& base, const std::vector<DesignVariable>& variables,
                                      const std::vector<double>& values, int subunit_count);

// Scores one design (as DesignEvaluator::Evaluate): the search needs only the objective, the failure flag and
// the constraints' feasibility and relative violation. Must be thread-safe and deterministic.
using DesignScorer = std::function<DesignEvaluation(const WindshieldParams&)>;

// One count. Thread-safe (evaluator is shared, the optimisation is local to the call).
CountDesign OptimizeSubunitCount(const DesignEvaluator& evaluator, const DesignStudy& study, int subunit_count);
CountDesign OptimizeSubunitCount(const DesignScorer& scorer, const DesignStudy& study, int subunit_count);

// Every count in [min, max], `threads` counts at a time. on_count_done is called from the worker
// thread that finished a count (may be empty; must be thread-safe).
DesignSearchResult RunDesignSearch(const DesignEvaluator& evaluator, const DesignStudy& study, int threads,
                                   const std::function<void(const CountDesign&)>& on_count_done = {});
// The same search over any scorer (the ride target's train in the loop).
DesignSearchResult RunDesignSearch(const DesignScorer& scorer, const DesignStudy& study, int threads,
                                   const std::function<void(const CountDesign&)>& on_count_done = {});

}  // namespace pneushield
