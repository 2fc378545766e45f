#pragma once
// Synthetic test conditions for the fit tests: periodic steady-state loops of a known model (through
// Device, an independent path from the fit's own residual code), optionally with seeded Gaussian
// noise, and lab-style records (start-up from rest, sampled, noisy, drifting) run through the
// measurement preprocessing.
#include <cmath>
#include <cstdint>
#include <random>
#include <string>
#include <vector>

#include "pneushield/core/error.hpp"
#include "pneushield/fit/fit_problem.hpp"
#include "pneushield/io/measurement_csv.hpp"
#include "pneushield/preprocess/loop_preprocess.hpp"
#include "pneushield/sim/device.hpp"

namespace pneushield::fit_test {

// Reproducible standard normal numbers on every platform (std::normal_distribution is not).
class Gaussian {
 public:
  explicit Gaussian(std::uint64_t seed) : engine_(seed) {}
  double operator()() {
    if (has_spare_) {
      has_spare_ = false;
      return spare_;
    }
    double u, v, s;
    do {
      u = Uniform() * 2.0 - 1.0;
      v = Uniform() * 2.0 - 1.0;
      s = u * u + v * v;
    } while (s >= 1.0 || s == 0.0);
    const double factor = std::sqrt(-2.0 * std::log(s) / s);
    spare_ = v * factor;
    has_spare_ = true;
    return u * factor;
  }
  double Uniform() { return static_cast<double>(engine_() >> 11) * 0x1.0p-53; }

 private:
  std::mt19937_64 engine_;
  bool has_spare_ = false;
  double spare_ = 0.0;
};

inline Device MakeDevice(const FitModel& model) {
  if (model.family == ModelFamily::kMaxwell) return Device(model.damper);
  return Device(model.windshield, ExcitationMode::kLongitudinal);
}

// The model's own loop at (f, X) sampled at `points` phase points from phase0, plus noise of
// standard deviation sigma_N (0: noise-free; the weights are then sigma_weight_N).
inline FitCondition SimulatedCondition(const FitModel& model, double frequency_Hz, double amplitude_m, double phase0,
                                       int points, double sigma_N, std::uint64_t seed, SolverOptions solver = {},
                                       double sigma_weight_N = 1.0) {
  solver.samples_per_period = points;
  const Device device = MakeDevice(model);
  const LoopResponse r = device.Respond(SinusoidalStroke(amplitude_m, frequency_Hz, phase0), solver);
  if (!r.ok()) throw NumericalError("test data: " + r.message);
  FitCondition c;
  c.label = std::to_string(frequency_Hz) + " Hz, " + std::to_string(amplitude_m * 1e3) + " mm";
  c.frequency_Hz = frequency_Hz;
  c.amplitude_m = amplitude_m;
  c.phase_of_first_sample_rad = phase0;
  c.displacement_m = r.loop.displacement;
  c.force_N = r.loop.force;
  Gaussian noise(seed);
  for (double& f : c.force_N) f += sigma_N * noise();
  c.sigma_N.assign(c.force_N.size(), sigma_N > 0.0 ? sigma_N : sigma_weight_N);
  c.sigma_is_noise = sigma_N > 0.0;
  PeriodicLoop loop = r.loop;
  loop.force = c.force_N;
  c.measured_metrics = ComputeLoopMetrics(loop);
  return c;
}

// A noise-free lab-style record: the device started from rest and driven for settle_cycles +
// cycles periods, sampled at sample_rate_Hz; only the last `cycles` periods are kept (a rig that
// waits for the start-up transient to die out before it records), on a time axis from 0.
inline TimeResponse CleanRecord(const FitModel& model, double frequency_Hz, double amplitude_m, double cycles,
                                double sample_rate_Hz, double settle_cycles = 0.0, const SolverOptions& solver = {}) {
  const Device device = MakeDevice(model);
  const double t_settle = settle_cycles / frequency_Hz;
  const std::size_t skip = static_cast<std::size_t>(std::round(t_settle * sample_rate_Hz));
  const std::size_t count = static_cast<std::size_t>(std::floor(cycles / frequency_Hz * sample_rate_Hz)) + 1;
  std::vector<double> times(skip + count);
  for (std::size_t k = 0; k < times.size(); ++k) times[k] = static_cast<double>(k) / sample_rate_Hz;
  TimeResponse r = device.Simulate(SinusoidalStroke(amplitude_m, frequency_Hz), times, solver);
  if (!r.ok()) throw NumericalError("test record: " + r.message);
  for (auto* v : {&r.time_s, &r.displacement, &r.force}) v->erase(v->begin(), v->begin() + static_cast<long>(skip));
  for (double& t : r.time_s) t -= static_cast<double>(skip) / sample_rate_Hz;
  return r;
}

// The record as a lab logs it: Gaussian force noise, a linear force drift, 0.1 N resolution.
inline Measurement NoisyRecord(const TimeResponse& clean, double force_noise_N, double drift_N_per_s,
                               std::uint64_t seed, const std::string& name) {
  Measurement m;
  m.source_file = name;
  m.time_s = clean.time_s;
  m.displacement_m = clean.displacement;
  Gaussian noise(seed);
  m.force_N.resize(clean.force.size());
  for (std::size_t k = 0; k < m.force_N.size(); ++k)
    m.force_N[k] =
        std::round((clean.force[k] + drift_N_per_s * clean.time_s[k] + force_noise_N * noise()) * 10.0) / 10.0;
  return m;
}

}  // namespace pneushield::fit_test
