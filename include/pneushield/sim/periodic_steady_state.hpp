#pragma once
// Periodic steady state of a force element under a periodic stroke: shooting (Newton on the one-period
// map, monodromy from CVODES sensitivities) with cycling as fallback, or cycling alone.
#include <string>
#include <vector>

#include "pneushield/model/force_element.hpp"
#include "pneushield/sim/excitation.hpp"

namespace pneushield {

enum class PssMethod { kShooting, kCycling };
PssMethod PssMethodFromString(const std::string& name);  // "shooting", "cycling"
std::string ToString(PssMethod method);

// explicit: Dormand-Prince 5(4) while the orbit is not stiff, CVODES BDF once it is; bdf: CVODES throughout.
enum class LoopIntegratorKind { kExplicit, kBdf };
LoopIntegratorKind LoopIntegratorKindFromString(const std::string& name);  // "explicit", "bdf"
std::string ToString(LoopIntegratorKind kind);

// Defaults from the accuracy study tests/sim/default_tolerance_test.cpp: every metric within 1e-5
// (relative) of a tightly converged run. rtol 1e-9, pss_tolerance 1e-9 and 2048 samples give the
// earlier, tighter accuracy (README, solver).
struct SolverOptions {
  double rtol = 1e-7;             // relative tolerance of the loop integrator
  double atol_Pa = 1e-6;          // CVODE absolute tolerance on pressures (state is P - P0)
  double pss_tolerance = 3e-6;    // accepted periodicity error of the loop, relative to the state's swing
  int max_periods = 400;          // periods integrated per loop before giving up
  PssMethod method = PssMethod::kShooting;
  int samples_per_period = 256;   // uniform loop samples used for metrics and loop CSVs
  LoopIntegratorKind integrator = LoopIntegratorKind::kExplicit;
  // Not a config key: shooting also returns d z/d ln(f) of the orbit (one more sensitivity column),
  // for the frequency predictor of a sweep (Characterize sets it with CharacterizationOptions::frequency_slope).
  bool frequency_slope = false;
  bool IsValid(std::string* why) const;
};

enum class SolveStatus { kConverged, kNotConverged, kIntegrationFailed };
std::string ToString(SolveStatus status);

struct PeriodicResponse {
  SolveStatus status = SolveStatus::kNotConverged;
  std::string message;
  int periods_integrated = 0;
  int newton_iterations = 0;
  long integrator_steps = 0;
  double period_s = 0.0;
  double periodicity_error = 0.0;  // estimated, relative to the state's swing
  int state_size = 0;
  std::vector<double> time_s;        // samples_per_period uniform samples of one period, from t = 0
  std::vector<double> displacement;  // stroke at the samples
  std::vector<double> force;         // element force at the samples
  std::vector<double> state;         // row-major samples x state_size
  std::vector<double> shooting_state;  // z at t = 0 of the converged orbit (warm start for a neighbour)
  std::vector<double> shooting_slope;  // d shooting_state/d ln(f) with options.frequency_slope (else empty)
  double min_pressure_ratio = 1.0;     // lowest downstream/upstream pressure ratio over the loop
  bool stiff = false;  // solver.integrator explicit: the orbit was found stiff and integrated by BDF
  bool ok() const { return status == SolveStatus::kConverged; }
};

// warm_start: shooting coordinates of a neighbouring loop's orbit (or null: start from equilibrium).
PeriodicResponse SolvePeriodicSteadyState(const ForceElement& element, const Stroke& stroke,
                                          const SolverOptions& options,
                                          const std::vector<double>* warm_start = nullptr);

}  // namespace pneushield
