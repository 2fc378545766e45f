#pragma once
// A device characterised under imposed strokes: the windshield (longitudinal force or yaw moment) or
// the inter-car hydraulic damper. Respond() gives the periodic steady-state loop of the whole device.
#include <memory>
#include <string>
#include <variant>
#include <vector>

#include "pneushield/metrics/loop_metrics.hpp"
#include "pneushield/model/maxwell_damper.hpp"
#include "pneushield/model/windshield.hpp"
#include "pneushield/sim/periodic_steady_state.hpp"

namespace pneushield {

// Shooting states of the orbits of a neighbouring loop, one per integrated subunit group.
using WarmStart = std::vector<std::vector<double>>;

struct LoopResponse {
  SolveStatus status = SolveStatus::kNotConverged;
  std::string message;
  int periods_integrated = 0;  // summed over integrated groups
  PeriodicLoop loop;           // whole device: displacement (m or rad) and force (N or N m)
  std::vector<double> time_s;
  std::vector<double> pressure_a_Pa, pressure_b_Pa;  // reference subunit (outermost, +y); NaN for the damper
  double min_pressure_ratio = 1.0;    // over every integrated subunit
  double max_pressure_swing_Pa = 0.0; // largest |Pa - Pb| over the loop
  bool stiff = false;                 // some orbit was found stiff and integrated by BDF (PeriodicResponse::stiff)
  bool has_metrics = false;           // sinusoidal strokes only
  LoopMetrics metrics;
  WarmStart warm_start;
  WarmStart warm_slope;  // d warm_start/d ln(f) per orbit with solver.frequency_slope (entries may be empty)
  bool ok() const { return status == SolveStatus::kConverged; }
};

// Response over a time span from the static (charged) state at the first time: start-up transient
// included. Used for measured excitation and for synthetic test-rig records.
struct TimeResponse {
  SolveStatus status = SolveStatus::kNotConverged;
  std::string message;
  std::vector<double> time_s, displacement, force;
  bool ok() const { return status == SolveStatus::kConverged; }
};

class Device {
 public:
  explicit Device(const Windshield& windshield);
  explicit Device(const MaxwellDamper& damper);
  Device(const WindshieldParams& params, ExcitationMode mode);
  explicit Device(const MaxwellDamperParams& params);

  bool is_windshield() const { return windshield_ != nullptr; }
  const Windshield* windshield() const { return windshield_.get(); }
  const MaxwellDamper* damper() const { return damper_.get(); }
  ExcitationMode mode() const;
  std::string Description() const;

  // Periodic steady state under a periodic stroke (a unit-lever stroke: displacement, or yaw angle in
  // yaw mode). Numerical failure is reported in the status, never thrown.
  LoopResponse Respond(const Stroke& stroke, const SolverOptions& options, const WarmStart* warm = nullptr) const;
  LoopResponse RespondSinusoid(double frequency_Hz, double amplitude, const SolverOptions& options,
                               const WarmStart* warm = nullptr) const;
  // Times must increase strictly. Numerical failure is reported in the status.
  TimeResponse Simulate(const Stroke& stroke, const std::vector<double>& times, const SolverOptions& options) const;

 private:
  std::shared_ptr<const Windshield> windshield_;
  std::shared_ptr<const MaxwellDamper> damper_;
};

}  // namespace pneushield
