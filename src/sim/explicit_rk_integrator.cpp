#include "explicit_rk_integrator_impl.hpp"

#include <algorithm>
#include <cmath>

#include "pneushield/core/error.hpp"
#include "sensitivity_rhs_impl.hpp"

namespace pneushield::sim_internal {
namespace {

// Dormand & Prince (1980), the tableau and error weights of DOPRI5 (Hairer, Norsett & Wanner,
// "Solving Ordinary Differential Equations I", II.4, II.6).
constexpr double c2 = 1.0 / 5.0, c3 = 3.0 / 10.0, c4 = 4.0 / 5.0, c5 = 8.0 / 9.0;
constexpr double a21 = 1.0 / 5.0;
constexpr double a31 = 3.0 / 40.0, a32 = 9.0 / 40.0;
constexpr double a41 = 44.0 / 45.0, a42 = -56.0 / 15.0, a43 = 32.0 / 9.0;
constexpr double a51 = 19372.0 / 6561.0, a52 = -25360.0 / 2187.0, a53 = 64448.0 / 6561.0, a54 = -212.0 / 729.0;
constexpr double a61 = 9017.0 / 3168.0, a62 = -355.0 / 33.0, a63 = 46732.0 / 5247.0, a64 = 49.0 / 176.0,
                 a65 = -5103.0 / 18656.0;
constexpr double a71 = 35.0 / 384.0, a73 = 500.0 / 1113.0, a74 = 125.0 / 192.0, a75 = -2187.0 / 6784.0,
                 a76 = 11.0 / 84.0;
constexpr double e1 = 71.0 / 57600.0, e3 = -71.0 / 16695.0, e4 = 71.0 / 1920.0, e5 = -17253.0 / 339200.0,
                 e6 = 22.0 / 525.0, e7 = -1.0 / 40.0;
// Continuous extension of order 4.
constexpr double d1 = -12715105075.0 / 11282082432.0, d3 = 87487479700.0 / 32700410799.0,
                 d4 = -10690763975.0 / 1880347072.0, d5 = 701980252875.0 / 199316789632.0,
                 d6 = -1453857185.0 / 822651844.0, d7 = 69997945.0 / 29380423.0;

// Step-size control (DOPRI5's defaults): PI controller, growth within [1/5, 10] per step.
constexpr double kSafety = 0.9;
constexpr double kMinFactor = 0.2;
constexpr double kMaxFactor = 10.0;
constexpr double kBeta = 0.04;
constexpr double kExponent = 0.2 - kBeta * 0.75;
// Stiffness: h |lambda| beyond the method's stability boundary on this many accepted steps (six
// ordinary ones in a row clear the count).
constexpr double kStabilityBoundary = 3.25;
constexpr int kStiffSteps = 15;
constexpr int kClearingSteps = 6;

}  // namespace

ExplicitRkIntegrator::ExplicitRkIntegrator(const ForceElement& element, const IntegratorSettings& settings,
                                           int sensitivity_count)
    : element_(element),
      settings_(settings),
      n_(element.StateSize()),
      ns_(sensitivity_count),
      size_(element.StateSize() * (1 + sensitivity_count)),
      atol_(element.AbsoluteTolerances(settings.atol_Pa)) {
  const std::size_t size = static_cast<std::size_t>(size_);
  jacobian_.assign(static_cast<std::size_t>(n_ * n_), 0.0);
  for (auto* v : {&u_, &u_new_, &stage_, &error_, &k1_, &k2_, &k3_, &k4_, &k5_, &k6_, &k7_, &sample_}) v->assign(size, 0.0);
  for (auto& d : dense_) d.assign(size, 0.0);
}

void ExplicitRkIntegrator::SetParameterSources(int first_column, std::vector<int> parameter_indices,
                                               std::vector<double> scales) {
  PNEUSHIELD_CHECK(scales.size() == parameter_indices.size()) << "one scale per parameter";
  PNEUSHIELD_CHECK(first_column >= 0 && first_column + static_cast<int>(parameter_indices.size()) <= ns_)
      << "parameter columns " << first_column << " + " << parameter_indices.size() << " exceed " << ns_
      << " sensitivities";
  first_parameter_column_ = first_column;
  parameter_columns_ = static_cast<int>(element_.ParameterNames().size());
  for (int p : parameter_indices) PNEUSHIELD_CHECK(p >= 0 && p < parameter_columns_) << "parameter index " << p;
  parameter_indices_ = std::move(parameter_indices);
  parameter_scales_ = std::move(scales);
  parameter_jacobian_.assign(static_cast<std::size_t>(n_ * parameter_columns_), 0.0);
}

void ExplicitRkIntegrator::SetFrequencySource(int column) {
  PNEUSHIELD_CHECK(column >= 0 && column < ns_) << "frequency column " << column << " of " << ns_ << " sensitivities";
  frequency_column_ = column;
  frequency_source_.assign(static_cast<std::size_t>(n_), 0.0);
}

bool ExplicitRkIntegrator::Rhs(const Stroke& stroke, double t, const double* u, double* u_dot) {
  // The sixth and seventh stages share t + h.
  if (!(t == motion_t_ && &stroke == motion_stroke_)) {
    stroke.Motion(t, &motion_x_, &motion_x_dot_);
    motion_t_ = t;
    motion_stroke_ = &stroke;
  }
  const double x = motion_x_, x_dot = motion_x_dot_;
  double* rest = frequency_column_ >= 0 ? frequency_source_.data() : nullptr;
  if (!element_.DerivativesAndJacobian(x, x_dot, u, u_dot, ns_ > 0 ? jacobian_.data() : nullptr, rest)) return false;
  if (ns_ == 0) return true;
  const int n = n_;
  // The columns follow the state in u: column k at u + n (1 + k).
  auto column = [&](int k) -> const double* { return u + n * (1 + k); };
  auto column_dot = [&](int k) { return u_dot + n * (1 + k); };
  ApplyStateJacobian(n, jacobian_.data(), ns_, column, column_dot);
  if (rest) AddFrequencySource(n, rest, 2.0 * M_PI / stroke.Period(), column_dot(frequency_column_));
  if (!parameter_indices_.empty()) {
    if (!element_.DerivativesParameterJacobian(x, x_dot, u, parameter_jacobian_.data())) return false;
    AddParameterSources(n, parameter_jacobian_.data(), parameter_columns_, parameter_indices_.data(),
                        parameter_scales_.data(), static_cast<int>(parameter_indices_.size()), first_parameter_column_,
                        ns_, column_dot);
  }
  for (int i = n; i < size_; ++i)
    if (!std::isfinite(u_dot[i])) return false;
  return true;
}

double ExplicitRkIntegrator::ErrorNorm(const double* u0, const double* u1, const double* error) const {
  // Weighted RMS norms as CVODES forms them: the state's, and (with sensitivity error control) each
  // sensitivity column's; the step is judged by the largest.
  double sum = 0.0;
  for (int i = 0; i < n_; ++i) {
    const double w = atol_[static_cast<std::size_t>(i)] + settings_.rtol * std::max(std::abs(u0[i]), std::abs(u1[i]));
    const double r = error[i] / w;
    sum += r * r;
  }
  double norm = std::sqrt(sum / n_);
  if (!settings_.sensitivity_error_control || ns_ == 0) return norm;
  const bool own = settings_.sensitivity_rtol > 0.0;
  for (int k = 0; k < ns_; ++k) {
    if (k == frequency_column_) continue;  // feeds only the sweep predictor
    double column = 0.0;
    for (int i = 0; i < n_; ++i) {
      const int c = n_ * (1 + k) + i;
      const double atol = own ? settings_.sensitivity_atol : atol_[static_cast<std::size_t>(i)];
      const double rtol = own ? settings_.sensitivity_rtol : settings_.rtol;
      const double w = atol + rtol * std::max(std::abs(u0[c]), std::abs(u1[c]));
      const double r = error[c] / w;
      column += r * r;
    }
    norm = std::max(norm, std::sqrt(column / n_));
  }
  return norm;
}

double ExplicitRkIntegrator::InitialStep(const Stroke& stroke, double t0, double t1, const double* u0,
                                         const double* f0) {
  // Hairer & Wanner's starting step (II.4), h = (0.01 / max(|f|, |f'|))^(1/5) in the error weights,
  // |f'| from a short difference step. Their further bound of 100 * 0.01 |y|/|f| is left out: the
  // state is the pressure change from the charge, which starts at zero.
  const double span = t1 - t0;
  double df = 0.0;
  for (int i = 0; i < n_; ++i) {
    const double w = atol_[static_cast<std::size_t>(i)] + settings_.rtol * std::abs(u0[i]);
    df += (f0[i] / w) * (f0[i] / w);
  }
  df = std::sqrt(df / n_);
  const double probe = 1e-4 * span;
  for (int i = 0; i < size_; ++i) stage_[static_cast<std::size_t>(i)] = u0[i] + probe * f0[i];
  if (!Rhs(stroke, t0 + probe, stage_.data(), k2_.data())) return probe;
  double d2 = 0.0;
  for (int i = 0; i < n_; ++i) {
    const double w = atol_[static_cast<std::size_t>(i)] + settings_.rtol * std::abs(u0[i]);
    const double r = (k2_[static_cast<std::size_t>(i)] - f0[i]) / w;
    d2 += r * r;
  }
  d2 = std::sqrt(d2 / n_) / probe;
  const double largest = std::max(df, d2);
  const double h = largest <= 1e-15 ? 1e-2 * span : std::pow(0.01 / largest, 0.2);
  return std::min(h, span);
}

IntegrationResult ExplicitRkIntegrator::Integrate(const Stroke& stroke, double t0, double t1, const double* state0,
                                                  const double* sens0, const std::vector<double>& sample_times,
                                                  const SampleObserver& observer, double* state1, double* sens1) {
  IntegrationResult result;
  motion_stroke_ = nullptr;
  const int size = size_;
  double* u = u_.data();
  double* un = u_new_.data();
  double* y = stage_.data();
  double *k1 = k1_.data(), *k2 = k2_.data(), *k3 = k3_.data(), *k4 = k4_.data(), *k5 = k5_.data(),
         *k6 = k6_.data(), *k7 = k7_.data();
  std::copy(state0, state0 + n_, u);
  for (int i = 0; i < n_ * ns_; ++i) u[n_ + i] = sens0[i];
  auto emit = [&](std::size_t index, double t, const double* v) {
    if (observer) observer(index, t, v, ns_ > 0 ? v + n_ : nullptr);
  };
  std::size_t next = 0;
  while (next < sample_times.size() && sample_times[next] <= t0) emit(next++, t0, u);

  auto fail = [&](const std::string& message) {
    result.ok = false;
    result.message = message;
    return result;
  };
  if (!Rhs(stroke, t0, u, k1))
    return fail("state outside the model's domain at t = " + FormatNumber(t0) + " s (e.g. a chamber emptied)");
  double h = last_step_ > 0.0 ? std::min(last_step_, t1 - t0) : InitialStep(stroke, t0, t1, u, k1);
  double t = t0;
  double previous_error = 1e-4;
  bool rejected = false;
  int stiff_count = 0, ordinary_count = 0;
  const double min_step = 1e-14 * std::max(1.0, std::abs(t1));
  long attempts = 0;
  while (t < t1) {
    if (++attempts > settings_.max_steps)
      return fail("more than " + std::to_string(settings_.max_steps) + " integrator steps before t = " +
                  FormatNumber(t1) + " s (stopped at t = " + FormatNumber(t) +
                  " s): the response is leaving the model's domain");
    if (h < min_step)
      return fail("step size fell below " + FormatNumber(min_step) + " s at t = " + FormatNumber(t) +
                  " s: the response is leaving the model's domain");
    const double proposal = h;
    const bool last = t + h >= t1 - 1e-12 * std::max(1.0, std::abs(t1));
    if (last) h = t1 - t;
    bool in_domain = true;
    auto stage = [&](double c, double* k, auto&& combine) {
      if (!in_domain) return;
      for (int i = 0; i < size; ++i) y[i] = u[i] + h * combine(i);
      in_domain = Rhs(stroke, t + c * h, y, k);
    };
    stage(c2, k2, [&](int i) { return a21 * k1[i]; });
    stage(c3, k3, [&](int i) { return a31 * k1[i] + a32 * k2[i]; });
    stage(c4, k4, [&](int i) { return a41 * k1[i] + a42 * k2[i] + a43 * k3[i]; });
    stage(c5, k5, [&](int i) { return a51 * k1[i] + a52 * k2[i] + a53 * k3[i] + a54 * k4[i]; });
    stage(1.0, k6, [&](int i) { return a61 * k1[i] + a62 * k2[i] + a63 * k3[i] + a64 * k4[i] + a65 * k5[i]; });
    // y now holds the sixth stage's argument, kept for the stiffness estimate.
    if (in_domain) {
      for (int i = 0; i < size; ++i)
        un[i] = u[i] + h * (a71 * k1[i] + a73 * k3[i] + a74 * k4[i] + a75 * k5[i] + a76 * k6[i]);
      in_domain = Rhs(stroke, t + h, un, k7);
    }
    if (!in_domain) {
      // Outside the model's domain: a shorter step, as CVODES retries after a recoverable failure.
      h = 0.25 * proposal;
      rejected = true;
      continue;
    }
    for (int i = 0; i < size; ++i)
      error_[static_cast<std::size_t>(i)] =
          h * (e1 * k1[i] + e3 * k3[i] + e4 * k4[i] + e5 * k5[i] + e6 * k6[i] + e7 * k7[i]);
    const double error = ErrorNorm(u, un, error_.data());
    if (!std::isfinite(error)) {
      h = 0.25 * proposal;
      rejected = true;
      continue;
    }
    const double growth = std::pow(std::max(error, 1e-300), kExponent);
    if (error > 1.0) {
      h = h / std::min(1.0 / kMinFactor, growth / kSafety);
      rejected = true;
      continue;
    }
    // Accepted.
    ++result.steps;
    double stiff_numerator = 0.0, stiff_denominator = 0.0;
    for (int i = 0; i < n_; ++i) {
      stiff_numerator += (k7[i] - k6[i]) * (k7[i] - k6[i]);
      stiff_denominator += (un[i] - y[i]) * (un[i] - y[i]);
    }
    if (stiff_denominator > 0.0 && h * std::sqrt(stiff_numerator / stiff_denominator) > kStabilityBoundary) {
      ordinary_count = 0;
      if (++stiff_count >= kStiffSteps) {
        result.stiff = true;
        return fail("stiff orbit at t = " + FormatNumber(t) + " s: explicit steps are stability-limited");
      }
    } else if (++ordinary_count >= kClearingSteps) {
      stiff_count = 0;
    }
    const double t_new = last ? t1 : t + h;
    if (next < sample_times.size() && sample_times[next] <= t_new) {
      double* r1 = dense_[0].data();
      double* r2 = dense_[1].data();
      double* r3 = dense_[2].data();
      double* r4 = dense_[3].data();
      double* r5 = dense_[4].data();
      for (int i = 0; i < size; ++i) {
        const double dy = un[i] - u[i];
        const double bspl = h * k1[i] - dy;
        r1[i] = u[i];
        r2[i] = dy;
        r3[i] = bspl;
        r4[i] = dy - h * k7[i] - bspl;
        r5[i] = h * (d1 * k1[i] + d3 * k3[i] + d4 * k4[i] + d5 * k5[i] + d6 * k6[i] + d7 * k7[i]);
      }
      double* v = sample_.data();
      while (next < sample_times.size() && sample_times[next] <= t_new) {
        const double ts = sample_times[next];
        if (ts >= t_new) {
          emit(next++, ts, un);
          continue;
        }
        const double theta = (ts - t) / h;
        const double theta1 = 1.0 - theta;
        for (int i = 0; i < size; ++i) v[i] = r1[i] + theta * (r2[i] + theta1 * (r3[i] + theta * (r4[i] + theta1 * r5[i])));
        emit(next++, ts, v);
      }
    }
    std::swap(u_, u_new_);
    u = u_.data();
    un = u_new_.data();
    std::swap(k1_, k7_);
    k1 = k1_.data();
    k7 = k7_.data();
    t = t_new;
    double factor = std::max(1.0 / kMaxFactor, std::min(1.0 / kMinFactor, growth / std::pow(previous_error, kBeta) / kSafety));
    double h_next = h / factor;
    if (rejected) h_next = std::min(h_next, h);
    previous_error = std::max(error, 1e-4);
    rejected = false;
    // The clipped last step says nothing about the orbit's scale; the next period starts from the
    // step the controller wanted before it.
    last_step_ = last ? std::max(proposal, h_next) : h_next;
    h = h_next;
  }
  std::copy(u, u + n_, state1);
  if (ns_ > 0) std::copy(u + n_, u + size, sens1);
  return result;
}

}  // namespace pneushield::sim_internal
