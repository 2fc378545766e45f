#include "vehicle_job_time_domain.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>

#include "pneushield/vehicle/running_stability.hpp"
#include "pneushield/vehicle/time_domain.hpp"
#include "vehicle_job_channels.hpp"

namespace pneushield::vehicle_job {

std::vector<CarOscillation> CarOscillations(const vehicle::LinearTrainModel& model, const vehicle::TimeDomainResult& run,
                                            const std::vector<En14363Row>& en14363, double sample_rate_Hz) {
  std::vector<CarOscillation> cars;
  if (run.wheel_rail.empty() || run.time_s.empty()) return cars;
  constexpr double kTwoPi = 2.0 * 3.14159265358979323846;
  constexpr double kWindow_s = 5.0;  // the ride's RMS window
  const std::size_t window =
      std::clamp<std::size_t>(static_cast<std::size_t>(std::lround(kWindow_s * sample_rate_Hz)), 1, run.time_s.size());
  for (int car = 0; car < static_cast<int>(model.car_labels.size()); ++car) {
    CarOscillation o;
    o.car = car;
    vehicle::OutputRole floor;
    floor.car = car;
    floor.quantity = vehicle::OutputQuantity::kAcceleration;
    floor.direction = vehicle::Axis::kY;
    floor.position = vehicle::OutputPosition::kFloorCentre;
    const int channel = model.FindOutput(floor);
    if (channel >= 0) {
      const std::vector<double>& acc = run.channels[static_cast<std::size_t>(channel)];
      o.f_Hz = vehicle::DominantFrequency_Hz(acc, sample_rate_Hz, kCarbodyHuntingBandLo_Hz, kCarbodyHuntingBandHi_Hz);
      const double lo = o.f_Hz - kOscillationHalfBand_Hz, hi = o.f_Hz + kOscillationHalfBand_Hz;
      o.acc_amplitude_m_s2 = std::sqrt(2.0) * vehicle::MaxSlidingRms(vehicle::BandPass(acc, sample_rate_Hz, lo, hi), window);
      o.displacement_amplitude_m = o.acc_amplitude_m_s2 / ((kTwoPi * o.f_Hz) * (kTwoPi * o.f_Hz));
      for (std::size_t k = 0; k < run.wheel_rail.size(); ++k) {
        const vehicle::WheelRailPort& port = model.wheel_rail[k];
        if (port.body < 0 || model.bodies[static_cast<std::size_t>(port.body)].role.car != car) continue;
        const std::vector<double>& y = run.wheel_rail[k].lateral_relative_m;
        const double amplitude = std::sqrt(2.0) * vehicle::MaxSlidingRms(vehicle::BandPass(y, sample_rate_Hz, lo, hi), window);
        double excursion = 0.0;
        for (double v : y) excursion = std::max(excursion, std::abs(v));
        o.wheelset_amplitude_m = std::isnan(o.wheelset_amplitude_m) ? amplitude : std::max(o.wheelset_amplitude_m, amplitude);
        o.wheelset_max_m = std::isnan(o.wheelset_max_m) ? excursion : std::max(o.wheelset_max_m, excursion);
      }
    }
    for (const En14363Row& row : en14363)
      if (row.car == model.car_labels[static_cast<std::size_t>(car)] &&
          (std::isnan(o.sigma_y_rms_max_N) || row.sigma_y_rms_N > o.sigma_y_rms_max_N)) {
        o.sigma_y_rms_max_N = row.sigma_y_rms_N;
        o.sigma_y_limit_N = row.sigma_y_limit_N;
      }
    cars.push_back(o);
  }
  return cars;
}

TimeDomainRide RunTimeDomain(const TimeDomainSpec& td, const FrequencyDomainSpec& fd,
                             const vehicle::TrackSection& track_section, const vehicle::TrainParams& train,
                             const vehicle::LinearTrainModel& model,
                             const std::function<void(double seconds)>& on_simulated) {
  TimeDomainRide out;
  const double speed = model.speed_m_s;
  vehicle::TrackSection track = track_section;
  if (td.seed) track.seed = *td.seed;
  const vehicle::TrackSpectrum spectrum = vehicle::MakeSpectrum(track);
  double x_min = 0.0, x_max = 0.0;
  for (const auto& in : model.inputs) {
    x_min = std::min(x_min, in.x_m);
    x_max = std::max(x_max, in.x_m);
  }
  const double length = speed * (td.warmup_s + td.duration_s) + (x_max - x_min) + 10.0;
  // The profile carries the analysis band (f_min..f_max at this speed), as the frequency domain sees it.
  const double kTwoPi = 2.0 * 3.14159265358979323846;
  const vehicle::TrackProfile profile(spectrum, track.components, length, kTwoPi * fd.f_min_Hz / speed,
                                      kTwoPi * fd.f_max_Hz / speed, track.seed);
  vehicle::TimeDomainOptions options;
  options.duration_s = td.duration_s;
  options.warmup_s = td.warmup_s;
  options.sample_rate_Hz = td.sample_rate_Hz;
  options.rtol = td.rtol;
  double reported_s = 0.0;  // simulated time passed to on_simulated so far
  if (on_simulated)
    options.on_output_time = [&](double t) {
      if (t - reported_s < 1.0) return;
      on_simulated(t - reported_s);
      reported_s = t;
    };
  const auto start = std::chrono::steady_clock::now();
  const vehicle::TimeDomainResult r = vehicle::SimulateTimeDomain(model, vehicle::ProfileInputs(model, profile), options);
  // The rest of the span, also when the run stopped early: the work of this case is done.
  if (on_simulated) on_simulated(td.warmup_s + td.duration_s - reported_s);
  out.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  out.ok = r.ok;
  out.message = r.message;
  out.steps = r.statistics.steps;
  if (!r.ok) return out;
  for (std::size_t c = 0; c < model.outputs.size(); ++c) {
    const vehicle::OutputChannel& output = model.outputs[c];
    if (!IsRideChannel(output)) continue;
    const std::string& name = output.name;
    const auto windows = vehicle::WindowedRide(r.channels[c], td.sample_rate_Hz, DirectionOf(output.role), 5.0);
    double w_max = -std::numeric_limits<double>::infinity(), w_sum = 0.0, rms_max = 0.0;
    for (const auto& w : windows) {
      w_max = std::max(w_max, w.sperling);
      w_sum += w.sperling;
      rms_max = std::max(rms_max, w.rms);
    }
    out.sperling_max[name] = windows.empty() ? NAN : w_max;
    out.sperling_mean[name] = windows.empty() ? NAN : w_sum / static_cast<double>(windows.size());
    out.rms_max[name] = rms_max;
    out.spectra[name] = vehicle::Welch(r.channels[c], td.sample_rate_Hz, 10.0, 0.5);
  }
  for (const auto& s : r.subunits)
    for (double x : s.stroke_m) out.max_stroke_m = std::max(out.max_stroke_m, std::abs(x));
  out.en14363 = En14363Rows(train, model, r, td.sample_rate_Hz);
  out.oscillation = CarOscillations(model, r, out.en14363, td.sample_rate_Hz);
  if (!r.wheel_rail.empty()) {
    const std::size_t lead = static_cast<std::size_t>(vehicle::LeadingWheelRailPort(model));
    out.guiding_wheelset = r.wheel_rail[lead].name;
    out.guiding_force_N = r.wheel_rail[lead].guiding_force_N;
    for (double t : r.time_s) out.guiding_distance_m.push_back(speed * t);
  }
  if (!td.histories) return out;
  TimeHistory& h = out.history;
  h.time_s = r.time_s;
  for (std::size_t c = 0; c < model.outputs.size(); ++c) {
    const vehicle::OutputChannel& output = model.outputs[c];
    if (IsMotorFloorChannel(model, output)) h.columns.push_back({output.name + " [" + output.unit + "]", output.role, r.channels[c]});
  }
  for (const auto& s : r.subunits) {
    h.columns.push_back({s.name + ".stroke [m]", {}, s.stroke_m});
    h.columns.push_back({s.name + ".force [N]", {}, s.force_N});
    h.columns.push_back({s.name + ".pressure_a [Pa]", {}, s.pressure_a_Pa});
    h.columns.push_back({s.name + ".pressure_b [Pa]", {}, s.pressure_b_Pa});
  }
  return out;
}

}  // namespace pneushield::vehicle_job
