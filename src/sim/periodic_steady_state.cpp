#include "pneushield/sim/periodic_steady_state.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>

#include "loop_integrator_impl.hpp"
#include "shooting_impl.hpp"
#include "pneushield/core/enum_names.hpp"
#include "pneushield/core/error.hpp"

namespace pneushield {
namespace {

constexpr EnumName<PssMethod> kMethodNames[] = {{PssMethod::kShooting, "shooting"}, {PssMethod::kCycling, "cycling"}};
constexpr EnumName<LoopIntegratorKind> kIntegratorNames[] = {{LoopIntegratorKind::kExplicit, "explicit"},
                                                             {LoopIntegratorKind::kBdf, "bdf"}};

// A period normally takes a few hundred BDF steps; far more means the orbit is leaving the model's
// domain, and the work is stopped rather than left to crawl.
constexpr long kMaxStepsPerPeriod = 50000;

// One integrated period: samples of state (and of d state / d z for shooting) plus the end state.
struct PeriodRun {
  std::vector<double> states;       // M x n row-major
  std::vector<double> sensitivity;  // M x (n x m), each block column-major
  std::vector<double> end_state;    // n
  std::vector<double> end_sensitivity;
  double swing = 0.0;               // largest peak-to-peak of a state component
  sim_internal::IntegrationResult integration;
};

// The shooting sensitivities take part in the error test, with their own loose tolerances: a loop
// accepted after one period is corrected to first order along them, so an uncontrolled monodromy
// error (measured: 6.6e-5 on one loop at rtol 3e-8) would pass straight into the metrics. At 1e-5
// the control costs no extra steps at the default rtol.
constexpr double kSensitivityRtol = 1e-5;
constexpr double kSensitivityAtol = 1e-6;  // per unit shooting coordinate

sim_internal::IntegratorSettings Settings(const SolverOptions& options) {
  sim_internal::IntegratorSettings settings{options.rtol, options.atol_Pa, kMaxStepsPerPeriod};
  settings.sensitivity_error_control = true;
  settings.sensitivity_rtol = kSensitivityRtol;
  settings.sensitivity_atol = kSensitivityAtol;
  return settings;
}

class PeriodIntegrator {
 public:
  // frequency_column >= 0: that sensitivity column is d state/d omega (CvodeIntegrator::SetFrequencySource).
  PeriodIntegrator(const ForceElement& element, const Stroke& stroke, const SolverOptions& options,
                   int sensitivity_count, int frequency_column = -1)
      : element_(element),
        stroke_(stroke),
        n_(element.StateSize()),
        ns_(sensitivity_count),
        period_(stroke.Period()),
        integrator_(element, Settings(options), sensitivity_count, options.integrator == LoopIntegratorKind::kExplicit) {
    if (frequency_column >= 0) integrator_.SetFrequencySource(frequency_column);
    const int m = options.samples_per_period;
    sample_times_.resize(static_cast<std::size_t>(m));
    for (int j = 0; j < m; ++j) sample_times_[static_cast<std::size_t>(j)] = period_ * j / m;
  }

  const std::vector<double>& sample_times() const { return sample_times_; }
  double period() const { return period_; }

  // Without samples only the end state (and sensitivities) are produced: Newton iterations far from
  // the orbit need nothing else.
  PeriodRun Run(const double* state0, const double* sens0, bool sample = true) {
    PeriodRun run;
    const std::size_t m = sample_times_.size();
    const std::size_t n = static_cast<std::size_t>(n_);
    const std::size_t block = n * static_cast<std::size_t>(ns_);
    run.states.resize(m * n);
    run.sensitivity.resize(m * block);
    run.end_state.resize(n);
    run.end_sensitivity.resize(block);
    auto observer = [&](std::size_t j, double, const double* y, const double* s) {
      std::copy(y, y + n, run.states.begin() + static_cast<std::ptrdiff_t>(j * n));
      if (s) std::copy(s, s + block, run.sensitivity.begin() + static_cast<std::ptrdiff_t>(j * block));
    };
    static const std::vector<double> kNoSamples;
    run.integration = integrator_.Integrate(stroke_, 0.0, period_, state0, sens0, sample ? sample_times_ : kNoSamples,
                                            observer, run.end_state.data(), run.end_sensitivity.data());
    run.swing = -1.0;
    if (run.integration.ok && sample) {
      run.swing = 0.0;
      for (std::size_t i = 0; i < n; ++i) {
        double lo = run.states[i], hi = run.states[i];
        for (std::size_t j = 1; j < m; ++j) {
          lo = std::min(lo, run.states[j * n + i]);
          hi = std::max(hi, run.states[j * n + i]);
        }
        run.swing = std::max(run.swing, hi - lo);
      }
    }
    return run;
  }

 private:
  const ForceElement& element_;
  const Stroke& stroke_;
  int n_;
  int ns_;
  double period_;
  std::vector<double> sample_times_;
  sim_internal::LoopIntegrator integrator_;
};

double Scale(double swing, const ForceElement& element, const SolverOptions& options) {
  const auto atol = element.AbsoluteTolerances(options.atol_Pa);
  return std::max(swing, 1e3 * *std::max_element(atol.begin(), atol.end()));
}

void FillLoop(const ForceElement& element, const Stroke& stroke, const std::vector<double>& times,
              PeriodRun& run, PeriodicResponse* out) {
  const std::size_t n = static_cast<std::size_t>(element.StateSize());
  const std::size_t m = times.size();
  out->state_size = static_cast<int>(n);
  out->time_s = times;
  out->displacement.resize(m);
  out->force.resize(m);
  std::vector<double> ratio(m);
  for (std::size_t j = 0; j < m; ++j) {
    const double x = stroke.Position(times[j]);
    const double* y = run.states.data() + j * n;
    out->displacement[j] = x;
    out->force[j] = element.Force(x, y);
    ratio[j] = element.ThrottlePressureRatio(y);
  }
  out->min_pressure_ratio = std::min(1.0, sim_internal::PeriodicMinimum(ratio));
  out->state = std::move(run.states);
}


void SolveByCycling(const ForceElement& element, const Stroke& stroke, const SolverOptions& options,
                    std::vector<double> z, int periods_budget, PeriodicResponse* out) {
  const int n = element.StateSize();
  const int m = element.ShootingSize();
  PeriodIntegrator integrator(element, stroke, options, 0);
  const double x0 = stroke.Position(0.0);
  std::vector<double> state(static_cast<std::size_t>(n)), dstate(static_cast<std::size_t>(n * m));
  std::vector<double> z_end(static_cast<std::size_t>(m));
  double previous_change = -1.0;
  for (int period = 0; period < periods_budget; ++period) {
    if (!element.StateFromShooting(x0, z.data(), state.data(), dstate.data())) {
      out->status = SolveStatus::kIntegrationFailed;
      out->message = "state left the model's domain while cycling (e.g. a chamber emptied)";
      return;
    }
    PeriodRun run = integrator.Run(state.data(), nullptr);
    ++out->periods_integrated;
    out->stiff = out->stiff || run.integration.handed_to_bdf;
    out->integrator_steps += run.integration.steps;
    if (!run.integration.ok) {
      out->status = SolveStatus::kIntegrationFailed;
      out->message = run.integration.message;
      return;
    }
    // Re-pin the shooting coordinates every period so integration error cannot drift the charged mass.
    element.ShootingFromState(run.end_state.data(), z_end.data());
    double change = 0.0;
    for (int i = 0; i < m; ++i) change = std::max(change, std::abs(z_end[static_cast<std::size_t>(i)] - z[static_cast<std::size_t>(i)]));
    change /= Scale(run.swing, element, options);
    // Distance to the orbit from the observed contraction: e ~ c * rho / (1 - rho).
    double error = change;
    if (previous_change > 0.0) {
      const double rho = std::min(change / previous_change, 0.999);
      error = change * std::max(rho, 0.0) / (1.0 - rho) + change * 1e-3;
    }
    previous_change = change;
    if (error <= options.pss_tolerance && period > 0) {
      out->status = SolveStatus::kConverged;
      out->periodicity_error = error;
      out->shooting_state = z;
      FillLoop(element, stroke, integrator.sample_times(), run, out);
      return;
    }
    z = z_end;
  }
  out->status = SolveStatus::kNotConverged;
  out->message = "cycling did not reach pss_tolerance " + FormatNumber(options.pss_tolerance) + " within " +
                 std::to_string(out->periods_integrated) + " periods";
  out->shooting_state = z;
}

}  // namespace

PssMethod PssMethodFromString(const std::string& name) { return EnumFromString(kMethodNames, name, "method"); }

std::string ToString(PssMethod method) { return EnumToString(kMethodNames, method); }

LoopIntegratorKind LoopIntegratorKindFromString(const std::string& name) {
  return EnumFromString(kIntegratorNames, name, "integrator");
}

std::string ToString(LoopIntegratorKind kind) { return EnumToString(kIntegratorNames, kind); }

std::string ToString(SolveStatus status) {
  switch (status) {
    case SolveStatus::kConverged: return "converged";
    case SolveStatus::kNotConverged: return "not_converged";
    case SolveStatus::kIntegrationFailed: return "integration_failed";
  }
  return "unknown";
}

bool SolverOptions::IsValid(std::string* why) const {
  auto fail = [&](const std::string& key, double value, const std::string& rule) {
    if (why) *why = "solver." + key + " = " + FormatNumber(value) + ": " + rule;
    return false;
  };
  if (!(rtol > 0.0 && rtol < 1e-2)) return fail("rtol", rtol, "must be in (0, 0.01)");
  if (!(atol_Pa > 0.0) || !std::isfinite(atol_Pa)) return fail("atol_Pa", atol_Pa, "must be > 0");
  if (!(pss_tolerance > 0.0 && pss_tolerance < 1e-2))
    return fail("pss_tolerance", pss_tolerance, "must be in (0, 0.01)");
  if (max_periods < 1) return fail("max_periods", max_periods, "must be >= 1");
  if (samples_per_period < 16 || samples_per_period % 4 != 0)
    return fail("samples_per_period", samples_per_period, "must be a multiple of 4 and >= 16");
  return true;
}

namespace {

PeriodicResponse SolveFrom(const ForceElement& element, const Stroke& stroke, const SolverOptions& options,
                           const std::vector<double>* warm_start) {
  const int n = element.StateSize();
  const int m = element.ShootingSize();
  PeriodicResponse out;
  out.period_s = stroke.Period();
  out.state_size = n;
  const double x0 = stroke.Position(0.0);

  std::vector<double> z(static_cast<std::size_t>(m));
  if (warm_start && warm_start->size() == static_cast<std::size_t>(m)) {
    z = *warm_start;
  } else {
    std::vector<double> equilibrium(static_cast<std::size_t>(n));
    element.EquilibriumState(x0, equilibrium.data());
    element.ShootingFromState(equilibrium.data(), z.data());
  }

  if (options.method == PssMethod::kCycling) {
    SolveByCycling(element, stroke, options, z, options.max_periods, &out);
    return out;
  }

  const Eigen::MatrixXd selection = sim_internal::ShootingSelection(element);
  // Columns: the m shooting directions, then (frequency_slope) d state/d omega.
  const int ns = m + (options.frequency_slope ? 1 : 0);
  PeriodIntegrator integrator(element, stroke, options, ns, options.frequency_slope ? m : -1);
  std::vector<double> state(static_cast<std::size_t>(n));
  std::vector<double> dstate_dz(static_cast<std::size_t>(n * m));  // row-major n x m
  std::vector<double> sens0(static_cast<std::size_t>(n * ns), 0.0);  // column-major n x ns
  // Accept the first-order corrected loop when the Newton step is small enough that its neglected
  // second-order term (~ step^2) is below pss_tolerance.
  const double accept_step = std::sqrt(options.pss_tolerance);
  std::vector<double> z_previous;
  double last_swing = -1.0;
  const int newton_budget = std::max(1, std::min(options.max_periods, 12));
  while (out.periods_integrated < newton_budget) {
    if (!element.StateFromShooting(x0, z.data(), state.data(), dstate_dz.data())) {
      if (z_previous.empty()) break;
      for (int i = 0; i < m; ++i) z[static_cast<std::size_t>(i)] = z_previous[static_cast<std::size_t>(i)] + 0.5 * (z[static_cast<std::size_t>(i)] - z_previous[static_cast<std::size_t>(i)]);
      continue;
    }
    for (int i = 0; i < n; ++i)
      for (int k = 0; k < m; ++k) sens0[static_cast<std::size_t>(k * n + i)] = dstate_dz[static_cast<std::size_t>(i * m + k)];
    // The first period from a guess is usually not accepted at tight pss_tolerance, so it skips the
    // dense loop samples; at a loose one (>= 1e-7) the first-order corrected first period usually is.
    const bool sample = out.newton_iterations > 0 || !warm_start || options.pss_tolerance >= 1e-7;
    PeriodRun run = integrator.Run(state.data(), sens0.data(), sample);
    ++out.periods_integrated;
    out.stiff = out.stiff || run.integration.handed_to_bdf;
    ++out.newton_iterations;
    out.integrator_steps += run.integration.steps;
    if (!run.integration.ok) {
      if (z_previous.empty()) {
        out.status = SolveStatus::kIntegrationFailed;
        out.message = run.integration.message;
        return out;
      }
      for (int i = 0; i < m; ++i) z[static_cast<std::size_t>(i)] = z_previous[static_cast<std::size_t>(i)] + 0.5 * (z[static_cast<std::size_t>(i)] - z_previous[static_cast<std::size_t>(i)]);
      continue;
    }
    const Eigen::Map<const Eigen::VectorXd> end_state(run.end_state.data(), n);
    const Eigen::Map<const Eigen::MatrixXd> end_sens(run.end_sensitivity.data(), n, m);  // leading m columns
    const Eigen::Map<const Eigen::VectorXd> z_vec(z.data(), m);
    const Eigen::VectorXd residual = selection * end_state - z_vec;
    const Eigen::MatrixXd jacobian = selection * end_sens - Eigen::MatrixXd::Identity(m, m);
    if (sample) last_swing = run.swing;
    const double scale = Scale(last_swing > 0.0 ? last_swing : 0.0, element, options);
    // Minimum-norm Newton step: a family of periodic orbits (e.g. a closed orifice, where every
    // charge split is periodic) makes the Jacobian singular with a zero residual; there a residual
    // within pss_tolerance and a step beyond the acceptance radius is integration noise, and the orbit
    // is kept as integrated. A small step is still taken: a weakly contracting orbit (monodromy
    // eigenvalue near 1, at high frequency) is off by residual/(1 - eigenvalue), far more than its
    // residual (measured: 1.4e-5 on a 10 Hz pressure swing when the step was dropped).
    const Eigen::CompleteOrthogonalDecomposition<Eigen::MatrixXd> decomposition = jacobian.completeOrthogonalDecomposition();
    Eigen::VectorXd step = decomposition.solve(-residual);
    double relative_step = step.lpNorm<Eigen::Infinity>() / scale;
    if (sample && residual.lpNorm<Eigen::Infinity>() <= options.pss_tolerance * scale &&
        !(relative_step <= accept_step)) {
      step.setZero();
      relative_step = 0.0;
    }
    if (std::isfinite(relative_step) && relative_step <= accept_step && !sample) {
      // Accepted without samples: integrate the corrected orbit once more for its loop.
      for (int i = 0; i < m; ++i) z[static_cast<std::size_t>(i)] += step(i);
      z_previous.clear();
      last_swing = -1.0;
      continue;
    }
    if (std::isfinite(relative_step) && relative_step <= accept_step) {
      // Loop of the orbit through z + step, to first order: y_j + S_j * step.
      const std::size_t samples = integrator.sample_times().size();
      for (std::size_t j = 0; j < samples; ++j) {
        const Eigen::Map<const Eigen::MatrixXd> s_j(run.sensitivity.data() + j * static_cast<std::size_t>(n * ns), n, m);
        Eigen::Map<Eigen::VectorXd> y_j(run.states.data() + j * static_cast<std::size_t>(n), n);
        y_j += s_j * step;
      }
      for (int i = 0; i < m; ++i) z[static_cast<std::size_t>(i)] += step(i);
      if (options.frequency_slope) {
        // Orbit condition G(z, omega) = P y_T - z = 0: dz/d ln(f) = -omega * G_z^-1 * P dy_T/d omega.
        const Eigen::Map<const Eigen::VectorXd> dy_domega(run.end_sensitivity.data() + static_cast<std::size_t>(n * m), n);
        const double omega = 2.0 * M_PI / stroke.Period();
        const Eigen::VectorXd slope = decomposition.solve(-(selection * dy_domega)) * omega;
        out.shooting_slope.assign(slope.data(), slope.data() + m);
      }
      out.status = SolveStatus::kConverged;
      out.periodicity_error = relative_step * relative_step;
      out.shooting_state = z;
      FillLoop(element, stroke, integrator.sample_times(), run, &out);
      return out;
    }
    if (!std::isfinite(relative_step)) break;
    z_previous = z;
    for (int i = 0; i < m; ++i) z[static_cast<std::size_t>(i)] += step(i);
  }
  // Newton did not settle: fall back to cycling from the last iterate.
  SolveByCycling(element, stroke, options, z_previous.empty() ? z : z, options.max_periods - out.periods_integrated,
                 &out);
  if (out.ok()) out.message = "shooting did not converge; cycling fallback used";
  return out;
}

}  // namespace

PeriodicResponse SolvePeriodicSteadyState(const ForceElement& element, const Stroke& stroke,
                                          const SolverOptions& options, const std::vector<double>* warm_start) {
  std::string why;
  if (!options.IsValid(&why)) throw InputError(why);
  PNEUSHIELD_CHECK(stroke.Period() > 0.0) << "periodic steady state needs a periodic stroke";
  PeriodicResponse out = SolveFrom(element, stroke, options, warm_start);
  if (out.ok() || !warm_start || out.periods_integrated >= options.max_periods) return out;
  // A predicted start far from the orbit (a sweep's large frequency step) can lead Newton and cycling
  // out of the model's domain; the static state is the safe start.
  SolverOptions rest = options;
  rest.max_periods = options.max_periods - out.periods_integrated;
  PeriodicResponse cold = SolveFrom(element, stroke, rest, nullptr);
  cold.periods_integrated += out.periods_integrated;
  cold.newton_iterations += out.newton_iterations;
  cold.integrator_steps += out.integrator_steps;
  cold.stiff = cold.stiff || out.stiff;
  if (cold.ok()) cold.message = "the warm start failed (" + out.message + "); solved from the static state";
  return cold;
}

}  // namespace pneushield
