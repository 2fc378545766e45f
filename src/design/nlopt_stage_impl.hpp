#pragma once
// Private: one NLopt run on the unit box [0, 1]^n (design/ owns NLopt; no NLopt type leaves src/).
//
// Status, not exceptions: every NLopt outcome that leaves a usable point (success codes, MAXEVAL,
// ROUNDOFF_LIMITED, a generic FAILURE after some evaluations) becomes StageResult::status; the
// caller keeps its own record of the best point, so a roundoff-limited stop loses nothing.
// Exceptions thrown by the objective never cross NLopt: they are caught in the callback, NLopt is
// told to stop (forced_stop), and the original exception is rethrown after optimize() returns
// (pagmo2 does the same). The one exception type passed through on purpose is nlopt's own
// roundoff_limited, which the NLopt C++ API defines as the way an objective reports "no further
// progress possible within rounding" — it ends up as status "roundoff_limited".
#include <cmath>
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

namespace pneushield::design_internal {

// Derivative-free, bound-constrained NLopt algorithms offered to users (config names = NLopt names).
const std::vector<std::string>& GlobalAlgorithmNames();  // GN_DIRECT_L, ...
const std::vector<std::string>& LocalAlgorithmNames();   // LN_BOBYQA, ...

struct StageSettings {
  std::string algorithm;        // an NLopt name from the lists above
  std::string local_algorithm;  // subsidiary optimiser for GN_MLSL / GN_MLSL_LDS (ignored otherwise)
  int max_evaluations = 100;
  double xtol_rel = 1e-6;
  double xtol_abs = 0.0;
  double ftol_rel = 0.0;
  double ftol_abs = 0.0;
  double stop_value = -HUGE_VAL;  // stop once f <= this (-inf: off)
  double initial_step = 0.0;      // local algorithms: initial step in the unit box (0: NLopt default)
  std::uint64_t seed = 1;         // NLopt's RNG (thread-local in NLopt 2.7) is seeded before the run
  bool IsValid(std::string* why) const;
};

struct StageResult {
  std::string status;  // lower-case NLopt result: "success", "stopval_reached", "ftol_reached",
                       // "xtol_reached", "maxeval_reached", "roundoff_limited", "failure", ...
  bool roundoff_limited = false;
  int evaluations = 0;
  std::vector<double> x;  // NLopt's returned point (the caller's own best record is authoritative)
  double value = HUGE_VAL;
};

// Minimises f over [0, 1]^n from x0 (size n >= 1, inside the box).
StageResult RunNloptStage(const StageSettings& settings, const std::function<double(const std::vector<double>&)>& f,
                          std::vector<double> x0);

}  // namespace pneushield::design_internal
