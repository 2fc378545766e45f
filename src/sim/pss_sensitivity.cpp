#include <Eigen/Dense>
#include <algorithm>
#include <cmath>

#include "loop_integrator_impl.hpp"
#include "shooting_impl.hpp"
#include "pneushield/core/error.hpp"
#include "pneushield/sim/parameter_sensitivity.hpp"

namespace pneushield {
namespace {

using Eigen::MatrixXd;
using Eigen::VectorXd;


sim_internal::IntegratorSettings Settings(const SolverOptions& options, long max_steps) {
  sim_internal::IntegratorSettings settings{options.rtol, options.atol_Pa, max_steps};
  // BDF: the sensitivities ride on the state's steps (no error control of their own); they are checked
  // against differences of whole solves in the tests, and the Newton/Gauss-Newton steps they feed
  // tolerate errors far larger than what this leaves. Explicit steps sized for the state alone leave
  // the sensitivities 2.6e-5 off where the flow function's slope jumps (the laminar band's edge), so
  // there they take part in the error test, with the state's tolerances.
  settings.sensitivity_error_control = options.integrator == LoopIntegratorKind::kExplicit;
  return settings;
}

class SensitivityShooter {
 public:
  SensitivityShooter(const ForceElement& element, const Stroke& stroke, const SolverOptions& options,
                     const std::vector<int>& parameters, const std::vector<double>& scales, long max_steps)
      : element_(element),
        stroke_(stroke),
        options_(options),
        n_(element.StateSize()),
        m_(element.ShootingSize()),
        np_(static_cast<int>(parameters.size())),
        ns_(m_ + np_),
        parameters_(parameters),
        scales_(scales),
        period_(stroke.Period()),
        x0_(stroke.Position(0.0)),
        selection_(sim_internal::ShootingSelection(element)),
        integrator_(element, Settings(options, max_steps), ns_, options.integrator == LoopIntegratorKind::kExplicit) {
    if (np_ > 0) integrator_.SetParameterSources(m_, parameters_, scales_);
    const int samples = options.samples_per_period;
    times_.resize(static_cast<std::size_t>(samples));
    for (int j = 0; j < samples; ++j) times_[static_cast<std::size_t>(j)] = period_ * j / samples;
    parameter_columns_ = static_cast<int>(element.ParameterNames().size());
    const auto atol = element.AbsoluteTolerances(options.atol_Pa);
    scale_floor_ = 1e3 * *std::max_element(atol.begin(), atol.end());
  }

  // Newton on the shooting map from z, each period carrying all sensitivities. True when converged
  // (out filled); false leaves z at the last iterate that could be integrated.
  bool Newton(std::vector<double>* z, int budget, PeriodicSensitivityResponse* out) {
    const std::size_t n = static_cast<std::size_t>(n_);
    const std::size_t m = static_cast<std::size_t>(m_);
    const std::size_t ns = static_cast<std::size_t>(ns_);
    const std::size_t p_cols = static_cast<std::size_t>(parameter_columns_);
    const std::size_t samples = times_.size();
    const double accept_step = std::sqrt(options_.pss_tolerance);
    std::vector<double> state(n), dstate_dz(n * m), dstate_dp(n * std::max<std::size_t>(p_cols, 1));
    std::vector<double> sens0(n * ns), end_state(n), end_sens(n * ns);
    std::vector<double> states(samples * n), sens(samples * n * ns);
    std::vector<double> z_previous;
    PeriodicResponse& r = out->response;
    for (int iteration = 0; iteration < budget; ++iteration) {
      bool ok = element_.StateFromShooting(x0_, z->data(), state.data(), dstate_dz.data());
      if (ok && np_ > 0) ok = element_.ShootingStateParameterJacobian(x0_, z->data(), dstate_dp.data());
      if (!ok) {
        if (!Backtrack(z, z_previous)) {
          r.message = "shooting state left the model's domain (e.g. a chamber emptied)";
          return false;
        }
        continue;
      }
      for (std::size_t i = 0; i < n; ++i) {
        for (std::size_t k = 0; k < m; ++k) sens0[k * n + i] = dstate_dz[i * m + k];
        for (std::size_t k = 0; k < static_cast<std::size_t>(np_); ++k)
          sens0[(m + k) * n + i] = scales_[k] * dstate_dp[i * p_cols + static_cast<std::size_t>(parameters_[k])];
      }
      auto observer = [&](std::size_t j, double, const double* y, const double* s) {
        std::copy(y, y + n, states.begin() + static_cast<std::ptrdiff_t>(j * n));
        std::copy(s, s + n * ns, sens.begin() + static_cast<std::ptrdiff_t>(j * n * ns));
      };
      const sim_internal::IntegrationResult run =
          integrator_.Integrate(stroke_, 0.0, period_, state.data(), sens0.data(), times_, observer, end_state.data(),
                                end_sens.data());
      ++r.periods_integrated;
      ++r.newton_iterations;
      r.integrator_steps += run.steps;
      r.stiff = r.stiff || run.handed_to_bdf;
      if (!run.ok) {
        r.message = run.message;
        if (!Backtrack(z, z_previous)) return false;
        continue;
      }
      // Newton step on G(z) = P*y_T - z with the monodromy block of the end sensitivities.
      const Eigen::Map<const VectorXd> y_end(end_state.data(), n_);
      const Eigen::Map<const MatrixXd> s_end(end_sens.data(), n_, ns_);
      const Eigen::Map<const VectorXd> z_vec(z->data(), m_);
      const VectorXd residual = selection_ * y_end - z_vec;
      const MatrixXd g_z = selection_ * s_end.leftCols(m_) - MatrixXd::Identity(m_, m_);
      const Eigen::FullPivLU<MatrixXd> lu(g_z);
      const VectorXd step = lu.solve(-residual);
      double swing = 0.0;
      for (std::size_t i = 0; i < n; ++i) {
        double lo = states[i], hi = states[i];
        for (std::size_t j = 1; j < samples; ++j) {
          lo = std::min(lo, states[j * n + i]);
          hi = std::max(hi, states[j * n + i]);
        }
        swing = std::max(swing, hi - lo);
      }
      const double relative_step = step.lpNorm<Eigen::Infinity>() / std::max(swing, scale_floor_);
      if (!std::isfinite(relative_step) || !lu.isInvertible()) {
        r.message = "shooting Newton step is not finite (singular monodromy)";
        return false;
      }
      if (relative_step > accept_step) {
        z_previous = *z;
        for (std::size_t i = 0; i < m; ++i) (*z)[i] += step(static_cast<Eigen::Index>(i));
        continue;
      }
      // Accepted: the loop of the orbit through z + step to first order, y_j + A_j*step, and the
      // parameter derivatives through dz*/dp.
      MatrixXd dz_dp;
      if (np_ > 0) dz_dp = lu.solve(-(selection_ * s_end.rightCols(np_)));
      for (std::size_t i = 0; i < m; ++i) (*z)[i] += step(static_cast<Eigen::Index>(i));
      r.time_s = times_;
      r.displacement.resize(samples);
      r.force.resize(samples);
      r.min_pressure_ratio = 1.0;
      out->parameter_count = np_;
      out->force_jacobian.assign(samples * static_cast<std::size_t>(np_), 0.0);
      out->shooting_jacobian.assign(m * static_cast<std::size_t>(np_), 0.0);
      for (std::size_t i = 0; i < m; ++i)
        for (std::size_t k = 0; k < static_cast<std::size_t>(np_); ++k)
          out->shooting_jacobian[i * static_cast<std::size_t>(np_) + k] =
              dz_dp(static_cast<Eigen::Index>(i), static_cast<Eigen::Index>(k)) / scales_[k];
      std::vector<double> force_gradient(n), force_dp(std::max<std::size_t>(p_cols, 1));
      for (std::size_t j = 0; j < samples; ++j) {
        const Eigen::Map<const MatrixXd> s_j(sens.data() + j * n * ns, n_, ns_);
        Eigen::Map<VectorXd> y_j(states.data() + j * n, n_);
        y_j += s_j.leftCols(m_) * step;
        const double x = stroke_.Position(times_[j]);
        r.displacement[j] = x;
        r.force[j] = element_.Force(x, y_j.data());
        r.min_pressure_ratio = std::min(r.min_pressure_ratio, element_.ThrottlePressureRatio(y_j.data()));
        if (np_ == 0) continue;
        element_.ForceStateGradient(x, y_j.data(), force_gradient.data());
        if (!element_.ForceParameterGradient(x, y_j.data(), force_dp.data())) {
          r.message = "force parameter gradient unavailable";
          out->force_jacobian.clear();
          out->shooting_jacobian.clear();
          return false;
        }
        const Eigen::Map<const VectorXd> grad(force_gradient.data(), n_);
        const VectorXd dy_du = (s_j.leftCols(m_) * dz_dp + s_j.rightCols(np_)).transpose() * grad;
        for (std::size_t k = 0; k < static_cast<std::size_t>(np_); ++k) {
          // d/du_k = scale_k * d/dp_k; report per unit p_k.
          const double dF_du = dy_du(static_cast<Eigen::Index>(k)) +
                               scales_[k] * force_dp[static_cast<std::size_t>(parameters_[k])];
          out->force_jacobian[j * static_cast<std::size_t>(np_) + k] = dF_du / scales_[k];
        }
      }
      bool finite = true;
      for (double f : r.force) finite = finite && std::isfinite(f);
      for (double d : out->force_jacobian) finite = finite && std::isfinite(d);
      if (!finite) {
        r.message = "loop or its derivatives are not finite";
        out->force_jacobian.clear();
        out->shooting_jacobian.clear();
        return false;
      }
      r.state_size = n_;
      r.state = std::move(states);
      r.shooting_state = *z;
      r.periodicity_error = relative_step * relative_step;
      r.status = SolveStatus::kConverged;
      r.message.clear();
      return true;
    }
    if (r.message.empty())
      r.message = "shooting Newton did not settle within " + std::to_string(budget) + " periods";
    return false;
  }

 private:
  // Halves the last Newton step after a failed integration; false when there is no step to halve.
  static bool Backtrack(std::vector<double>* z, const std::vector<double>& z_previous) {
    if (z_previous.empty()) return false;
    bool moved = false;
    for (std::size_t i = 0; i < z->size(); ++i) {
      const double next = z_previous[i] + 0.5 * ((*z)[i] - z_previous[i]);
      moved = moved || next != (*z)[i];
      (*z)[i] = next;
    }
    return moved;
  }

  const ForceElement& element_;
  const Stroke& stroke_;
  const SolverOptions& options_;
  int n_, m_, np_, ns_;
  std::vector<int> parameters_;
  std::vector<double> scales_;
  double period_, x0_;
  MatrixXd selection_;
  sim_internal::LoopIntegrator integrator_;
  std::vector<double> times_;
  int parameter_columns_ = 0;
  double scale_floor_ = 0.0;
};

}  // namespace

PeriodicSensitivityResponse SolvePeriodicSteadyStateWithSensitivity(const ForceElement& element, const Stroke& stroke,
                                                                    const SolverOptions& options,
                                                                    const std::vector<int>& parameter_indices,
                                                                    const std::vector<double>& parameter_scales,
                                                                    const std::vector<double>* warm_start,
                                                                    long max_steps_per_period,
                                                                    int max_fallback_periods) {
  std::string why;
  if (!options.IsValid(&why)) throw InputError(why);
  PNEUSHIELD_CHECK(stroke.Period() > 0.0) << "periodic steady state needs a periodic stroke";
  const int columns = static_cast<int>(element.ParameterNames().size());
  for (int p : parameter_indices)
    PNEUSHIELD_CHECK(p >= 0 && p < columns) << "parameter index " << p << " of " << columns;
  std::vector<double> scales = parameter_scales;
  if (scales.empty()) scales.assign(parameter_indices.size(), 1.0);
  PNEUSHIELD_CHECK(scales.size() == parameter_indices.size()) << "one scale per parameter";
  for (double s : scales) PNEUSHIELD_CHECK(s > 0.0 && std::isfinite(s)) << "parameter scale " << s;

  PeriodicSensitivityResponse out;
  out.response.period_s = stroke.Period();
  out.response.state_size = element.StateSize();
  const int m = element.ShootingSize();
  std::vector<double> z(static_cast<std::size_t>(m));
  if (warm_start && warm_start->size() == z.size()) {
    z = *warm_start;
  } else {
    std::vector<double> equilibrium(static_cast<std::size_t>(element.StateSize()));
    element.EquilibriumState(stroke.Position(0.0), equilibrium.data());
    element.ShootingFromState(equilibrium.data(), z.data());
  }
  const std::vector<double> z_start = z;
  PNEUSHIELD_CHECK(max_steps_per_period > 0 && max_fallback_periods >= 0) << "step and period budgets";
  SensitivityShooter shooter(element, stroke, options, parameter_indices, scales, max_steps_per_period);
  const int budget = std::max(1, std::min(options.max_periods, 12));
  if (shooter.Newton(&z, budget, &out)) return out;

  // Newton did not settle: the plain solver (with its cycling fallback) finds the orbit, then one
  // sensitivity-augmented Newton period from there gives the loop and its derivatives.
  const int used = out.response.periods_integrated;
  if (max_fallback_periods == 0 || options.max_periods <= used) {
    out.response.status = SolveStatus::kNotConverged;
    out.force_jacobian.clear();
    return out;
  }
  SolverOptions fallback_options = options;
  fallback_options.max_periods = std::max(1, std::min(options.max_periods - used, max_fallback_periods));
  PeriodicResponse fallback = SolvePeriodicSteadyState(element, stroke, fallback_options, &z_start);
  out.response.periods_integrated += fallback.periods_integrated;
  out.response.integrator_steps += fallback.integrator_steps;
  if (!fallback.ok()) {
    out.response.status = fallback.status;
    out.response.message = fallback.message;
    out.force_jacobian.clear();
    return out;
  }
  if (parameter_indices.empty()) {
    fallback.periods_integrated = out.response.periods_integrated;
    fallback.integrator_steps = out.response.integrator_steps;
    fallback.newton_iterations += out.response.newton_iterations;
    out.response = std::move(fallback);
    return out;
  }
  z = fallback.shooting_state;
  out.response.message.clear();
  if (shooter.Newton(&z, 3, &out)) {
    out.response.message = "shooting did not converge from the start guess; cycling fallback used";
    return out;
  }
  out.response.status = SolveStatus::kNotConverged;
  out.force_jacobian.clear();
  return out;
}

}  // namespace pneushield
