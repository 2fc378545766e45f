#include "pneushield/sim/excitation.hpp"

#include <gsl/gsl_errno.h>
#include <gsl/gsl_spline.h>

#include <algorithm>
#include <cmath>

#include "pneushield/core/error.hpp"

namespace pneushield {

SinusoidalStroke::SinusoidalStroke(double amplitude, double frequency_Hz, double phase_rad)
    : amplitude_(amplitude), frequency_Hz_(frequency_Hz), phase_rad_(phase_rad), omega_(2.0 * M_PI * frequency_Hz) {
  PNEUSHIELD_CHECK(frequency_Hz > 0.0) << "frequency " << frequency_Hz;
}

double SinusoidalStroke::Position(double t) const { return amplitude_ * std::sin(omega_ * t + phase_rad_); }
double SinusoidalStroke::Velocity(double t) const {
  return amplitude_ * omega_ * std::cos(omega_ * t + phase_rad_);
}
void SinusoidalStroke::Motion(double t, double* x, double* x_dot) const {
  const double phase = omega_ * t + phase_rad_;
  *x = amplitude_ * std::sin(phase);
  *x_dot = amplitude_ * omega_ * std::cos(phase);
}
std::unique_ptr<Stroke> SinusoidalStroke::Scaled(double factor) const {
  return std::make_unique<SinusoidalStroke>(amplitude_ * factor, frequency_Hz_, phase_rad_);
}

struct SampledStroke::Spline {
  gsl_spline* spline = nullptr;
  ~Spline() { gsl_spline_free(spline); }
};

SampledStroke::SampledStroke(std::vector<double> time_s, std::vector<double> position, double period_s)
    : time_s_(std::move(time_s)), position_(std::move(position)), period_s_(period_s) {
  if (time_s_.size() != position_.size() || time_s_.size() < 4)
    throw InputError("sampled stroke: need at least 4 (time, position) samples of equal count");
  for (std::size_t i = 1; i < time_s_.size(); ++i)
    if (!(time_s_[i] > time_s_[i - 1]))
      throw InputError("sampled stroke: time must increase strictly (sample " + std::to_string(i) + ")");
  if (period_s_ < 0.0) throw InputError("sampled stroke: period must be >= 0");
  if (period_s_ > 0.0) {
    if (!(time_s_.back() < time_s_.front() + period_s_))
      throw InputError("sampled stroke: periodic samples must lie within one period");
    time_s_.push_back(time_s_.front() + period_s_);
    position_.push_back(position_.front());
  }
  gsl_set_error_handler_off();
  spline_ = std::make_unique<Spline>();
  const gsl_interp_type* type = period_s_ > 0.0 ? gsl_interp_cspline_periodic : gsl_interp_cspline;
  spline_->spline = gsl_spline_alloc(type, time_s_.size());
  PNEUSHIELD_CHECK(spline_->spline != nullptr);
  const int status = gsl_spline_init(spline_->spline, time_s_.data(), position_.data(), time_s_.size());
  if (status != GSL_SUCCESS)
    throw InputError(std::string("sampled stroke: spline set-up failed: ") + gsl_strerror(status));
}

SampledStroke::~SampledStroke() = default;

double SampledStroke::Wrap(double t) const {
  const double t0 = time_s_.front();
  if (period_s_ > 0.0) {
    double u = std::fmod(t - t0, period_s_);
    if (u < 0.0) u += period_s_;
    return t0 + u;
  }
  return std::clamp(t, t0, time_s_.back());
}

double SampledStroke::Position(double t) const {
  return gsl_spline_eval(spline_->spline, Wrap(t), nullptr);
}

double SampledStroke::Velocity(double t) const {
  if (period_s_ == 0.0 && (t < time_s_.front() || t > time_s_.back())) return 0.0;
  return gsl_spline_eval_deriv(spline_->spline, Wrap(t), nullptr);
}

std::unique_ptr<Stroke> SampledStroke::Scaled(double factor) const {
  std::vector<double> t = time_s_;
  std::vector<double> x = position_;
  if (period_s_ > 0.0) {
    t.pop_back();
    x.pop_back();
  }
  for (double& value : x) value *= factor;
  return std::make_unique<SampledStroke>(std::move(t), std::move(x), period_s_);
}

}  // namespace pneushield
