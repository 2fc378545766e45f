#pragma once
// Nonlinear running stability of a train with nonlinear wheel-rail contacts (CONTACT.md section 7):
// the ramp-down (speed falling linearly after a lateral disturbance on ideal track), the bifurcation
// diagram (limit-cycle amplitude against constant speed, from small and large disturbances or by
// continuation of the limit-cycle branch), and EN 14363's
// running-stability criteria on any time-domain run.
#include <optional>
#include <string>
#include <vector>

#include "pneushield/vehicle/linear_model.hpp"
#include "pneushield/vehicle/time_domain.hpp"

namespace pneushield::vehicle {

struct RampDownOptions {
  double speed_start_km_h = 500.0;
  double speed_end_km_h = 200.0;
  double deceleration_km_h_per_s = 1.0;
  double initial_lateral_m = 0.005;   // the leading wheelset's lateral offset at the start
  double threshold_m = 5e-4;          // the limit cycle has died when every envelope is below this
  double envelope_window_s = 1.0;     // the envelope: max |y - y_t| over this trailing window
  double report_step_km_h = 1.0;      // stability.csv's speed step
  TimeDomainOptions time;             // tolerances; duration, warm-up and speed schedule are set here
};

struct RampDownResult {
  bool ok = true;
  std::string message;                 // names the condition when !ok (the run left the contact table ...)
  std::vector<std::string> wheelsets;  // model.wheel_rail's names
  std::vector<double> speed_km_h;      // falling, every report_step_km_h
  std::vector<std::vector<double>> envelope_m;  // [wheelset][speed]
  // The speed where the last envelope falls below the threshold for good (the nonlinear critical speed);
  // empty when the train did not hunt at the start or never stopped (below the end speed).
  std::optional<double> critical_speed_km_h;
  // The ramp started on a limit cycle: after the disturbance's first two envelope windows the train's
  // envelope held above the threshold (two windows running at >= 0.8 of the one before), where a start
  // transient decays.
  bool hunting_at_start = false;
  sim::OdeStatistics statistics;
};

// The wheel-rail port (index into model.wheel_rail) nearest the front in the direction of travel; -1
// without nonlinear contacts.
int LeadingWheelRailPort(const LinearTrainModel& model);

// The model must carry nonlinear wheel-rail contacts (model.wheel_rail); its inputs are held at zero
// (ideal track). The leading wheelset is the one nearest the front in the direction of travel.
RampDownResult RampDown(const LinearTrainModel& model, const RampDownOptions& options);

// How the bifurcation diagram visits its speeds. Independent: every speed from rest with each
// disturbance, in parallel. Continuation: the limit-cycle branch traced from the highest speed down, each
// run starting from the previous one's final state (positions, velocities, element states), the first
// from the largest disturbance, until the cycle dies (the fold); at every speed also a run from rest with
// the smallest disturbance, whose fate is the stationary solution's stability.
enum class BifurcationMethod { kIndependent, kContinuation };
std::string ToString(BifurcationMethod method);  // "independent", "continuation"

struct BifurcationOptions {
  std::vector<double> speeds_km_h;
  std::vector<double> disturbances_m = {5e-4, 8e-3};  // small and large initial offsets of the leading wheelset
  double duration_s = 12.0;        // at each speed
  double settle_window_s = 3.0;    // amplitude: max |y - y_t| over the last window, over the wheelsets
  // A run has settled on the limit cycle when its amplitude is at or above this, else on the stationary
  // solution (the ramp-down's threshold).
  double threshold_m = 5e-4;
  BifurcationMethod method = BifurcationMethod::kIndependent;
  TimeDomainOptions time;
  int threads = 0;                 // 0: all cores; results do not depend on it
};

enum class BifurcationBranch { kStationary, kLimitCycle };
std::string ToString(BifurcationBranch branch);  // "stationary", "limit_cycle"

struct BifurcationPoint {
  double speed_km_h = 0.0;
  // The leading wheelset's lateral offset at the start: the disturbance from rest, or, continued, its
  // displacement relative to the track in the previous run's final state.
  double disturbance_m = 0.0;
  double amplitude_m = 0.0;   // the limit cycle's amplitude (0 when the motion decayed)
  std::string wheelset;       // where the amplitude is largest
  bool ok = true;
  std::string message;
  // Continuation: the point's place on the traced branch (0: the run from rest with the largest
  // disturbance, then each continued from the one before); -1: a run from rest off the branch.
  int continuation_step = -1;
  BifurcationBranch branch = BifurcationBranch::kStationary;  // what the run settled on (threshold_m)
  double frequency_Hz = 0.0;  // of that wheelset's motion over the settle window; 0 on the stationary branch
};

// Independent: the speeds in the given order, per speed one point per disturbance. Continuation: the
// speeds from the highest down, per speed the run from rest with the smallest disturbance, then the
// continued run while the limit-cycle branch lives (the first one from rest with the largest disturbance).
std::vector<BifurcationPoint> BifurcationDiagram(const LinearTrainModel& model, const BifurcationOptions& options);

// The fold of the limit-cycle branch (the nonlinear critical speed by continuation): the lowest speed at
// which the traced branch is on the limit cycle, when the next continued run lost it; empty without a
// traced branch, when it lives down to the lowest speed or a run on it failed. The fold lies between that
// speed and the next lower one visited.
std::optional<double> ContinuationFoldSpeed_km_h(const std::vector<BifurcationPoint>& points);

// EN 14363 running stability (the standard's simplified and normal measuring methods, as simulated):
//  - the sum of guiding forces Sigma Y of each wheelset, RMS over a sliding 100 m window, against half
//    Prud'homme's limit: (Sigma Y)_rms,lim = (10 kN + P0/3) / 2, P0 the static axle load;
//  - the bogie frame's lateral acceleration band-filtered to f0 +- 2 Hz (f0 the hunting frequency, the
//    spectrum's peak), RMS over a sliding 100 m window, against (12 - m_b/5)/2 m/s^2, m_b the bogie mass in t.
double SigmaYRmsLimit_N(double static_axle_load_N);
double BogieAccelerationRmsLimit_m_s2(double bogie_mass_kg);
// The largest RMS of x over windows of `window_samples` consecutive samples (mean not removed: Sigma Y's
// zero is physical). Requires window_samples <= x.size().
double MaxSlidingRms(const std::vector<double>& x, std::size_t window_samples);
// x band-passed to [f_lo, f_hi] Hz (ideal filter on the record's discrete Fourier transform, mean removed).
std::vector<double> BandPass(const std::vector<double>& x, double sample_rate_Hz, double f_lo_Hz, double f_hi_Hz);
// The frequency of the largest spectral line of x in [f_lo, f_hi] (Hann-windowed periodogram).
double DominantFrequency_Hz(const std::vector<double>& x, double sample_rate_Hz, double f_lo_Hz, double f_hi_Hz);

}  // namespace pneushield::vehicle
