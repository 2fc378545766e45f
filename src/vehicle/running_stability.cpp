#include "pneushield/vehicle/running_stability.hpp"

#include <gsl/gsl_errno.h>
#include <gsl/gsl_fft_halfcomplex.h>
#include <gsl/gsl_fft_real.h>

#include <algorithm>
#include <cmath>
#include <deque>
#include <functional>
#include <memory>

#include "pneushield/core/error.hpp"
#include "pneushield/core/parallel_for.hpp"
#include "pneushield/vehicle/ride_index.hpp"
#include "pneushield/vehicle/wheelset_contact.hpp"
#include "vehicle/fft_size_impl.hpp"

namespace pneushield::vehicle {
namespace {

constexpr double kKmh = 1.0 / 3.6;

int LeadingPort(const LinearTrainModel& model) {
  PNEUSHIELD_CHECK(!model.wheel_rail.empty()) << "running stability needs nonlinear wheel-rail contacts";
  return LeadingWheelRailPort(model);
}

// The DOF that carries a wheelset's lateral displacement (its y row's largest entry).
int LateralDof(const WheelRailPort& port) {
  Eigen::Index dof = 0;
  port.y_row.cwiseAbs().maxCoeff(&dof);
  return static_cast<int>(dof);
}

InputSource IdealTrack(const LinearTrainModel& model) {
  const int m = model.InputCount();
  return [m](double, double* u, double* ud) {
    for (int i = 0; i < m; ++i) u[i] = ud[i] = 0.0;
  };
}

// max |x| over a trailing window of w samples, at every sample (a monotone deque).
std::vector<double> TrailingMaxAbs(const std::vector<double>& x, std::size_t w) {
  std::vector<double> out(x.size());
  std::deque<std::size_t> window;
  for (std::size_t i = 0; i < x.size(); ++i) {
    while (!window.empty() && std::abs(x[window.back()]) <= std::abs(x[i])) window.pop_back();
    window.push_back(i);
    if (window.front() + w <= i) window.pop_front();
    out[i] = std::abs(x[window.front()]);
  }
  return out;
}

}  // namespace

int LeadingWheelRailPort(const LinearTrainModel& model) {
  int best = -1;
  double best_distance = 1e300;
  for (std::size_t k = 0; k < model.wheel_rail.size(); ++k) {
    const WheelRailPort& port = model.wheel_rail[k];
    const double distance = port.alignment_input >= 0 ? model.DistanceBehindLead(port.alignment_input) : 1e299;
    if (distance < best_distance) {
      best_distance = distance;
      best = static_cast<int>(k);
    }
  }
  return best;
}

namespace {

// Whether the ramp starts on a limit cycle rather than in the decay of its start disturbance. The train's
// envelope (the largest wheelset's) is read at the end of each envelope window; after the first two
// (where the disturbance passes down the train), while it stays at or above the threshold it must hold
// in kHoldWindows windows running: each at least kHoldRatio of the one before. A decaying start transient
// falls faster (S1002 on 60E1 at 1:20 from 650 km/h: to 0.44-0.6 of the previous window); a limit cycle
// changes only with the speed (1:40 at 5 km/h per s: 0.9-0.95 per 1 s window).
constexpr double kHoldRatio = 0.8;
constexpr int kHoldWindows = 2;

bool HoldsALimitCycle(const std::vector<std::vector<double>>& envelopes, std::size_t window, double threshold_m) {
  if (envelopes.empty()) return false;
  auto train_envelope = [&](std::size_t i) {
    double e = 0.0;
    for (const auto& w : envelopes) e = std::max(e, w[i]);
    return e;
  };
  const std::size_t n = envelopes.front().size();
  int held = 0;
  for (std::size_t k = 3; k * window < n; ++k) {
    const double now = train_envelope(k * window), before = train_envelope((k - 1) * window);
    if (now < threshold_m) return false;
    held = now >= kHoldRatio * before ? held + 1 : 0;
    if (held >= kHoldWindows) return true;
  }
  return false;
}

}  // namespace

RampDownResult RampDown(const LinearTrainModel& model, const RampDownOptions& options) {
  if (!(options.speed_start_km_h > options.speed_end_km_h && options.speed_end_km_h > 0))
    throw InputError("analysis.nonlinear_stability: speed_start_km_h = " + FormatNumber(options.speed_start_km_h) +
                     ", speed_end_km_h = " + FormatNumber(options.speed_end_km_h) + ": the start must exceed the end, both > 0");
  if (!(options.deceleration_km_h_per_s > 0))
    throw InputError("analysis.nonlinear_stability.deceleration_km_h_per_s = " +
                     FormatNumber(options.deceleration_km_h_per_s) + ": must be > 0");
  RampDownResult result;
  const int lead = LeadingPort(model);
  for (const WheelRailPort& port : model.wheel_rail) result.wheelsets.push_back(port.name);

  TimeDomainOptions time = options.time;
  const double v0 = options.speed_start_km_h, v1 = options.speed_end_km_h, rate = options.deceleration_km_h_per_s;
  time.warmup_s = 0.0;
  time.duration_s = (v0 - v1) / rate;
  time.speed_schedule = [v0, rate](double t) { return (v0 - rate * t) * kKmh; };
  time.initial_displacements = {{LateralDof(model.wheel_rail[static_cast<std::size_t>(lead)]), options.initial_lateral_m}};
  const TimeDomainResult run = SimulateTimeDomain(model, IdealTrack(model), time);
  result.ok = run.ok;
  result.message = run.message;
  result.statistics = run.statistics;

  const std::size_t window =
      std::max<std::size_t>(1, static_cast<std::size_t>(std::lround(options.envelope_window_s * time.sample_rate_Hz)));
  std::vector<std::vector<double>> envelopes;
  for (const WheelRailHistory& h : run.wheel_rail) envelopes.push_back(TrailingMaxAbs(h.lateral_relative_m, window));
  // Report every report_step_km_h, at the sample whose speed is nearest.
  const double step = options.report_step_km_h > 0 ? options.report_step_km_h : 1.0;
  for (double v = v0; v >= v1 - 1e-9; v -= step) {
    const double t = (v0 - v) / rate;
    const long i = std::lround(t * time.sample_rate_Hz);
    if (i < 0 || i >= static_cast<long>(run.time_s.size())) break;
    result.speed_km_h.push_back(v);
  }
  result.envelope_m.assign(envelopes.size(), {});
  for (std::size_t w = 0; w < envelopes.size(); ++w)
    for (double v : result.speed_km_h)
      result.envelope_m[w].push_back(envelopes[w][static_cast<std::size_t>(std::lround((v0 - v) / rate * time.sample_rate_Hz))]);

  // The critical speed: the last sample at which any envelope is at or above the threshold; the motion
  // has died below it. It is one only when the train hunted at the start (HoldsALimitCycle): otherwise
  // the envelope that crosses the threshold is the start disturbance's decay.
  if (!run.time_s.empty()) {
    long last_above = -1;
    for (std::size_t i = 0; i < run.time_s.size(); ++i)
      for (const auto& e : envelopes)
        if (e[i] >= options.threshold_m) last_above = static_cast<long>(i);
    result.hunting_at_start = HoldsALimitCycle(envelopes, window, options.threshold_m);
    if (result.hunting_at_start && last_above + 1 < static_cast<long>(run.time_s.size()))
      result.critical_speed_km_h = v0 - rate * run.time_s[static_cast<std::size_t>(last_above)];
  }
  return result;
}

std::string ToString(BifurcationMethod method) {
  return method == BifurcationMethod::kContinuation ? "continuation" : "independent";
}

std::string ToString(BifurcationBranch branch) {
  return branch == BifurcationBranch::kLimitCycle ? "limit_cycle" : "stationary";
}

namespace {

// The frequency of x over [begin, end) from its crossings of the window's mean (linearly interpolated):
// half a period between consecutive crossings; 0 with fewer than three crossings.
double CrossingFrequency_Hz(const std::vector<double>& x, std::size_t begin, std::size_t end, double sample_rate_Hz) {
  if (end <= begin + 1) return 0.0;
  double mean = 0.0;
  for (std::size_t i = begin; i < end; ++i) mean += x[i];
  mean /= static_cast<double>(end - begin);
  int crossings = 0;
  double first = 0.0, last = 0.0;
  for (std::size_t i = begin; i + 1 < end; ++i) {
    const double a = x[i] - mean, b = x[i + 1] - mean;
    if (!((a < 0.0 && b >= 0.0) || (a >= 0.0 && b < 0.0))) continue;
    const double t = static_cast<double>(i) + a / (a - b);
    if (crossings++ == 0) first = t;
    last = t;
  }
  if (crossings < 3 || !(last > first)) return 0.0;
  return 0.5 * static_cast<double>(crossings - 1) * sample_rate_Hz / (last - first);
}

// One constant-speed run of the bifurcation diagram: from rest with p->disturbance_m at the leading
// wheelset, or from `initial_state` when given; fills p's amplitude, wheelset, branch and frequency, and
// returns the run's final state (empty when it failed).
std::vector<double> BifurcationRun(const LinearTrainModel& model, const BifurcationOptions& options, int lateral_dof,
                                   const std::vector<double>& initial_state, BifurcationPoint* p) {
  TimeDomainOptions time = options.time;
  time.warmup_s = 0.0;
  time.duration_s = options.duration_s;
  const double speed = p->speed_km_h * kKmh;
  time.speed_schedule = [speed](double) { return speed; };
  if (initial_state.empty())
    time.initial_displacements = {{lateral_dof, p->disturbance_m}};
  else
    time.initial_state = initial_state;
  TimeDomainResult run = SimulateTimeDomain(model, IdealTrack(model), time);
  p->ok = run.ok;
  p->message = run.message;
  if (!run.ok) return {};
  const std::size_t count = run.time_s.size();
  const std::size_t window = std::min(count, static_cast<std::size_t>(std::lround(options.settle_window_s * time.sample_rate_Hz)));
  std::size_t largest = 0;
  for (std::size_t w = 0; w < run.wheel_rail.size(); ++w) {
    const auto& y = run.wheel_rail[w].lateral_relative_m;
    double amplitude = 0.0;
    for (std::size_t i = count - window; i < count; ++i) amplitude = std::max(amplitude, std::abs(y[i]));
    if (amplitude > p->amplitude_m) {
      p->amplitude_m = amplitude;
      p->wheelset = run.wheel_rail[w].name;
      largest = w;
    }
  }
  p->branch = p->amplitude_m >= options.threshold_m ? BifurcationBranch::kLimitCycle : BifurcationBranch::kStationary;
  if (p->branch == BifurcationBranch::kLimitCycle)
    p->frequency_Hz = CrossingFrequency_Hz(run.wheel_rail[largest].lateral_relative_m, count - window, count, time.sample_rate_Hz);
  return std::move(run.final_state);
}

// The leading wheelset's lateral displacement relative to the track in a final state.
double LeadingLateral_m(const LinearTrainModel& model, int lead, const std::vector<double>& state) {
  const WheelRailPort& port = model.wheel_rail[static_cast<std::size_t>(lead)];
  // Ideal track: the rails stay at zero, so the displacement is the wheelset's own.
  const Eigen::Map<const Eigen::VectorXd> q(state.data(), model.DofCount());
  return port.y_row.dot(q);
}

}  // namespace

std::vector<BifurcationPoint> BifurcationDiagram(const LinearTrainModel& model, const BifurcationOptions& options) {
  const int lead = LeadingPort(model);
  const int lateral_dof = LateralDof(model.wheel_rail[static_cast<std::size_t>(lead)]);
  std::vector<BifurcationPoint> points;
  if (options.method == BifurcationMethod::kIndependent) {
    for (double v : options.speeds_km_h)
      for (double d : options.disturbances_m) {
        BifurcationPoint p;
        p.speed_km_h = v;
        p.disturbance_m = d;
        points.push_back(p);
      }
    ParallelFor(static_cast<int>(points.size()), options.threads,
                [&](int k) { BifurcationRun(model, options, lateral_dof, {}, &points[static_cast<std::size_t>(k)]); });
    return points;
  }

  PNEUSHIELD_CHECK(!options.disturbances_m.empty()) << "continuation needs a disturbance";
  std::vector<double> speeds = options.speeds_km_h;
  std::sort(speeds.begin(), speeds.end(), std::greater<double>());
  const double small = *std::min_element(options.disturbances_m.begin(), options.disturbances_m.end());
  const double large = *std::max_element(options.disturbances_m.begin(), options.disturbances_m.end());
  std::vector<BifurcationPoint> stationary(speeds.size()), branch;
  for (std::size_t k = 0; k < speeds.size(); ++k) {
    stationary[k].speed_km_h = speeds[k];
    stationary[k].disturbance_m = small;
  }
  // Job 0 traces the branch (serial in speed, the longest job: first); the others are the runs from rest.
  ParallelFor(static_cast<int>(speeds.size()) + 1, options.threads, [&](int job) {
    if (job > 0) {
      BifurcationRun(model, options, lateral_dof, {}, &stationary[static_cast<std::size_t>(job - 1)]);
      return;
    }
    std::vector<double> state;
    for (std::size_t k = 0; k < speeds.size(); ++k) {
      BifurcationPoint p;
      p.speed_km_h = speeds[k];
      p.continuation_step = static_cast<int>(k);
      p.disturbance_m = k == 0 ? large : LeadingLateral_m(model, lead, state);
      state = BifurcationRun(model, options, lateral_dof, state, &p);
      branch.push_back(p);
      // The cycle died (the branch folded above this speed) or the run failed: nothing left to continue.
      if (!p.ok || p.branch == BifurcationBranch::kStationary) break;
    }
  });
  for (std::size_t k = 0; k < speeds.size(); ++k) {
    points.push_back(stationary[k]);
    if (k < branch.size()) points.push_back(branch[k]);
  }
  return points;
}

std::optional<double> ContinuationFoldSpeed_km_h(const std::vector<BifurcationPoint>& points) {
  std::vector<const BifurcationPoint*> branch;
  for (const BifurcationPoint& p : points)
    if (p.continuation_step >= 0) branch.push_back(&p);
  std::sort(branch.begin(), branch.end(),
            [](const BifurcationPoint* a, const BifurcationPoint* b) { return a->continuation_step < b->continuation_step; });
  for (std::size_t k = 0; k + 1 < branch.size(); ++k) {
    const BifurcationPoint& here = *branch[k];
    const BifurcationPoint& next = *branch[k + 1];
    if (!here.ok || here.branch != BifurcationBranch::kLimitCycle) return std::nullopt;
    if (next.ok && next.branch == BifurcationBranch::kStationary) return here.speed_km_h;
  }
  return std::nullopt;
}

double SigmaYRmsLimit_N(double static_axle_load_N) { return 0.5 * (10e3 + static_axle_load_N / 3.0); }

double BogieAccelerationRmsLimit_m_s2(double bogie_mass_kg) { return 0.5 * (12.0 - bogie_mass_kg / 1000.0 / 5.0); }

double MaxSlidingRms(const std::vector<double>& x, std::size_t window_samples) {
  PNEUSHIELD_CHECK(window_samples >= 1 && window_samples <= x.size())
      << "sliding RMS over " << window_samples << " of " << x.size() << " samples";
  double sum = 0.0;
  for (std::size_t i = 0; i < window_samples; ++i) sum += x[i] * x[i];
  double best = sum;
  for (std::size_t i = window_samples; i < x.size(); ++i) {
    sum += x[i] * x[i] - x[i - window_samples] * x[i - window_samples];
    best = std::max(best, sum);
  }
  return std::sqrt(std::max(best, 0.0) / static_cast<double>(window_samples));
}

std::vector<double> BandPass(const std::vector<double>& x, double sample_rate_Hz, double f_lo_Hz, double f_hi_Hz) {
  const std::size_t n = x.size();
  if (n < 2) return std::vector<double>(n, 0.0);
  const std::size_t size = NextFastEvenSize(n);
  double mean = 0.0;
  for (double v : x) mean += v;
  mean /= static_cast<double>(n);
  std::vector<double> buffer(size, 0.0);
  for (std::size_t i = 0; i < n; ++i) buffer[i] = x[i] - mean;
  gsl_fft_real_wavetable* wavetable = gsl_fft_real_wavetable_alloc(size);
  gsl_fft_real_workspace* workspace = gsl_fft_real_workspace_alloc(size);
  gsl_fft_halfcomplex_wavetable* inverse = gsl_fft_halfcomplex_wavetable_alloc(size);
  PNEUSHIELD_CHECK(wavetable && workspace && inverse) << "FFT tables of " << size;
  PNEUSHIELD_CHECK(gsl_fft_real_transform(buffer.data(), 1, size, wavetable, workspace) == GSL_SUCCESS);
  const double df = sample_rate_Hz / static_cast<double>(size);
  auto keep = [&](std::size_t k) {
    const double f = static_cast<double>(k) * df;
    return f >= f_lo_Hz && f <= f_hi_Hz;
  };
  if (!keep(0)) buffer[0] = 0.0;
  for (std::size_t k = 1; 2 * k < size; ++k)
    if (!keep(k)) buffer[2 * k - 1] = buffer[2 * k] = 0.0;
  if (!keep(size / 2)) buffer[size - 1] = 0.0;
  PNEUSHIELD_CHECK(gsl_fft_halfcomplex_inverse(buffer.data(), 1, size, inverse, workspace) == GSL_SUCCESS);
  gsl_fft_halfcomplex_wavetable_free(inverse);
  gsl_fft_real_workspace_free(workspace);
  gsl_fft_real_wavetable_free(wavetable);
  buffer.resize(n);
  return buffer;
}

double DominantFrequency_Hz(const std::vector<double>& x, double sample_rate_Hz, double f_lo_Hz, double f_hi_Hz) {
  if (x.size() < 4) return 0.0;
  const Spectrum s = HannPeriodogram(x.data(), x.size(), sample_rate_Hz);
  double best_f = 0.0, best = -1.0;
  for (std::size_t k = 0; k < s.f_Hz.size(); ++k)
    if (s.f_Hz[k] >= f_lo_Hz && s.f_Hz[k] <= f_hi_Hz && s.psd[k] > best) {
      best = s.psd[k];
      best_f = s.f_Hz[k];
    }
  return best_f;
}

}  // namespace pneushield::vehicle
