#include "pneushield/sim/device.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "cvode_integrator_impl.hpp"
#include "shooting_impl.hpp"
#include "pneushield/core/error.hpp"

namespace pneushield {

Device::Device(const Windshield& windshield) : windshield_(std::make_shared<Windshield>(windshield)) {}
Device::Device(const MaxwellDamper& damper) : damper_(std::make_shared<MaxwellDamper>(damper)) {}
Device::Device(const WindshieldParams& params, ExcitationMode mode)
    : windshield_(std::make_shared<Windshield>(params, mode)) {}
Device::Device(const MaxwellDamperParams& params) : damper_(std::make_shared<MaxwellDamper>(params)) {}

ExcitationMode Device::mode() const {
  return windshield_ ? windshield_->mode() : ExcitationMode::kLongitudinal;
}

std::string Device::Description() const {
  if (damper_) return "Maxwell damper (" + ToString(damper_->params().law) + ")";
  const int n = windshield_->params().subunit_count;
  return std::to_string(n) + (n == 1 ? " subunit, " : " subunits, ") + ToString(windshield_->mode());
}

namespace {

// One element from its equilibrium at times[0], force at every time (weighted into `force`).
bool AccumulateTransient(const ForceElement& element, const Stroke& stroke, const std::vector<double>& times,
                         const SolverOptions& options, double weight, std::vector<double>* force, std::string* message) {
  sim_internal::CvodeIntegrator integrator(element, {options.rtol, options.atol_Pa, 5000000}, 0);
  std::vector<double> state0(static_cast<std::size_t>(element.StateSize()));
  std::vector<double> state1(state0.size());
  element.EquilibriumState(stroke.Position(times.front()), state0.data());
  auto observer = [&](std::size_t j, double t, const double* y, const double*) {
    (*force)[j] += weight * element.Force(stroke.Position(t), y);
  };
  const auto result = integrator.Integrate(stroke, times.front(), times.back(), state0.data(), nullptr, times,
                                           observer, state1.data(), nullptr);
  if (!result.ok) *message = result.message;
  return result.ok;
}

}  // namespace

TimeResponse Device::Simulate(const Stroke& stroke, const std::vector<double>& times,
                              const SolverOptions& options) const {
  TimeResponse out;
  if (times.size() < 2) throw InputError("simulate: need at least 2 output times");
  for (std::size_t i = 1; i < times.size(); ++i)
    if (!(times[i] > times[i - 1])) throw InputError("simulate: output times must increase strictly");
  out.time_s = times;
  out.force.assign(times.size(), 0.0);
  out.displacement.resize(times.size());
  for (std::size_t j = 0; j < times.size(); ++j) out.displacement[j] = stroke.Position(times[j]);
  bool ok = true;
  if (damper_) {
    ok = AccumulateTransient(*damper_, stroke, times, options, 1.0, &out.force, &out.message);
  } else {
    for (const SubunitGroup& group : windshield_->groups()) {
      for (int side = 0; side < 2 && ok; ++side) {
        const bool positive = side == 0;
        const double weight = windshield_->OutputWeight(group, positive);
        if (weight == 0.0) continue;
        const auto sub_stroke = stroke.Scaled((positive ? 1.0 : -1.0) * group.lever_arm_m);
        ok = AccumulateTransient(windshield_->subunit(), *sub_stroke, times, options, weight, &out.force, &out.message);
      }
    }
  }
  out.status = ok ? SolveStatus::kConverged : SolveStatus::kIntegrationFailed;
  return out;
}

LoopResponse Device::RespondSinusoid(double frequency_Hz, double amplitude, const SolverOptions& options,
                                     const WarmStart* warm) const {
  return Respond(SinusoidalStroke(amplitude, frequency_Hz), options, warm);
}

LoopResponse Device::Respond(const Stroke& stroke, const SolverOptions& options, const WarmStart* warm) const {
  LoopResponse out;
  out.status = SolveStatus::kConverged;
  const std::size_t samples = static_cast<std::size_t>(options.samples_per_period);
  out.loop.force.assign(samples, 0.0);
  const double nan = std::numeric_limits<double>::quiet_NaN();

  auto absorb = [&](const PeriodicResponse& r) {
    out.periods_integrated += r.periods_integrated;
    out.min_pressure_ratio = std::min(out.min_pressure_ratio, r.min_pressure_ratio);
    out.stiff = out.stiff || r.stiff;
    out.warm_start.push_back(r.shooting_state);
    out.warm_slope.push_back(r.shooting_slope);
    if (!r.ok() && out.ok()) {
      out.status = r.status;
      out.message = r.message;
    }
  };

  if (damper_) {
    const PeriodicResponse r =
        SolvePeriodicSteadyState(*damper_, stroke, options, warm && !warm->empty() ? &(*warm)[0] : nullptr);
    absorb(r);
    if (r.ok()) {
      out.time_s = r.time_s;
      out.loop.displacement = r.displacement;
      out.loop.force = r.force;
      out.pressure_a_Pa.assign(samples, nan);
      out.pressure_b_Pa.assign(samples, nan);
    }
  } else {
    const Windshield& w = *windshield_;
    const bool half_wave = stroke.HalfWaveSymmetric();
    std::size_t warm_index = 0;
    bool reference_set = false;
    for (const SubunitGroup& group : w.groups()) {
      // With half-wave symmetry, the -y side follows the +y orbit half a period later.
      const int sides = (half_wave || group.count_negative == 0 || group.count_positive == 0) ? 1 : 2;
      for (int side = 0; side < sides; ++side) {
        const bool positive = sides == 1 ? group.count_positive > 0 || half_wave : side == 0;
        const double sign = positive ? 1.0 : -1.0;
        const std::unique_ptr<Stroke> sub_stroke = stroke.Scaled(sign * group.lever_arm_m);
        const std::vector<double>* z0 =
            warm && warm_index < warm->size() && !(*warm)[warm_index].empty() ? &(*warm)[warm_index] : nullptr;
        ++warm_index;
        const PeriodicResponse r = SolvePeriodicSteadyState(w.subunit(), *sub_stroke, options, z0);
        absorb(r);
        if (!r.ok()) break;
        if (out.time_s.empty()) out.time_s = r.time_s;
        const std::size_t n = static_cast<std::size_t>(r.state_size);
        if (!reference_set) {
          out.pressure_a_Pa.resize(samples);
          out.pressure_b_Pa.resize(samples);
          for (std::size_t j = 0; j < samples; ++j)
            w.subunit().ChamberPressures(&r.state[j * n], &out.pressure_a_Pa[j], &out.pressure_b_Pa[j]);
          reference_set = true;
        }
        std::vector<double> negative_swing(samples);
        for (std::size_t j = 0; j < samples; ++j) negative_swing[j] = -std::abs(r.state[j * n] - r.state[j * n + 1]);
        out.max_pressure_swing_Pa = std::max(out.max_pressure_swing_Pa, -sim_internal::PeriodicMinimum(negative_swing));
        if (sides == 1) {
          const double weight_plus = w.OutputWeight(group, true);
          const double weight_minus = w.OutputWeight(group, false);
          // Positive side (or the only side) integrated with stroke +arm*x; a negative-only group was
          // integrated with -arm*x, so its weight carries the sign.
          const bool integrated_positive = positive;
          for (std::size_t j = 0; j < samples; ++j) {
            const double f = r.force[j];
            if (integrated_positive) {
              out.loop.force[j] += weight_plus * f;
              if (weight_minus != 0.0) out.loop.force[j] += weight_minus * r.force[(j + samples / 2) % samples];
            } else {
              out.loop.force[j] += weight_minus * f;
            }
          }
        } else {
          const double weight = w.OutputWeight(group, positive);
          for (std::size_t j = 0; j < samples; ++j) out.loop.force[j] += weight * r.force[j];
        }
      }
      if (!out.ok()) break;
    }
    if (out.ok()) {
      out.loop.displacement.resize(samples);
      for (std::size_t j = 0; j < samples; ++j) out.loop.displacement[j] = stroke.Position(out.time_s[j]);
    }
  }

  if (out.ok()) {
    if (const auto* sine = dynamic_cast<const SinusoidalStroke*>(&stroke)) {
      out.loop.frequency_Hz = sine->frequency_Hz();
      out.loop.amplitude = std::abs(sine->amplitude());
      out.loop.phase_of_first_sample_rad = sine->phase_rad() + (sine->amplitude() < 0 ? M_PI : 0.0);
      out.loop.exact_sinusoid = true;  // the displacement samples are the stroke itself
      if (out.loop.amplitude > 0.0) {
        out.metrics = ComputeLoopMetrics(out.loop);
        out.has_metrics = true;
      }
    } else {
      out.loop.frequency_Hz = 1.0 / stroke.Period();
    }
  }
  return out;
}

}  // namespace pneushield
