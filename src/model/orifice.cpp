#include "pneushield/model/orifice.hpp"

#include <algorithm>
#include <cmath>

#include "pneushield/core/error.hpp"

namespace pneushield {

double CriticalPressureRatio(double k) { return std::pow(2.0 / (k + 1.0), k / (k - 1.0)); }

OrificeFlowFunction::OrificeFlowFunction(double heat_capacity_ratio, double laminar_pressure_ratio)
    : k_(heat_capacity_ratio),
      critical_ratio_(CriticalPressureRatio(heat_capacity_ratio)),
      laminar_ratio_(laminar_pressure_ratio) {
  PNEUSHIELD_CHECK(k_ > 1.0) << "k=" << k_;
  PNEUSHIELD_CHECK(laminar_ratio_ > critical_ratio_ && laminar_ratio_ < 1.0) << "r_lam=" << laminar_ratio_;
  psi_critical_ = SubsonicValue(critical_ratio_);
  psi_laminar_ = SubsonicValue(laminar_ratio_);
}

double OrificeFlowFunction::SubsonicValue(double r) const {
  const double g = 2.0 * k_ / (k_ - 1.0) * (std::pow(r, 2.0 / k_) - std::pow(r, (k_ + 1.0) / k_));
  return std::sqrt(std::max(g, 0.0));
}

double OrificeFlowFunction::Value(double r) const {
  if (r <= critical_ratio_) return psi_critical_;
  if (r >= laminar_ratio_) return psi_laminar_ * (1.0 - r) / (1.0 - laminar_ratio_);
  return SubsonicValue(r);
}

double OrificeFlowFunction::Slope(double r) const {
  if (r <= critical_ratio_) return 0.0;
  if (r >= laminar_ratio_) return -psi_laminar_ / (1.0 - laminar_ratio_);
  const double psi = SubsonicValue(r);
  const double dg = 2.0 * k_ / (k_ - 1.0) *
                    ((2.0 / k_) * std::pow(r, 2.0 / k_ - 1.0) - ((k_ + 1.0) / k_) * std::pow(r, 1.0 / k_));
  return dg / (2.0 * psi);
}

void OrificeFlowFunction::ValueAndSlope(double r, double* value, double* slope) const {
  const bool subsonic = r > critical_ratio_ && r < laminar_ratio_;
  ValueAndSlopeFromRoot(r, subsonic ? std::pow(r, 1.0 / k_) : 0.0, value, slope);
}

void OrificeFlowFunction::ValueAndSlopeFromRoot(double r, double a, double* value, double* slope) const {
  if (r <= critical_ratio_) {
    *value = psi_critical_;
    *slope = 0.0;
    return;
  }
  if (r >= laminar_ratio_) {
    *value = psi_laminar_ * (1.0 - r) / (1.0 - laminar_ratio_);
    *slope = -psi_laminar_ / (1.0 - laminar_ratio_);
    return;
  }
  // r^(2/k) = a^2 and r^((k+1)/k) = r a with a = r^(1/k).
  const double g = 2.0 * k_ / (k_ - 1.0) * (a * a - r * a);
  const double psi = std::sqrt(std::max(g, 0.0));
  const double dg = 2.0 * k_ / (k_ - 1.0) * ((2.0 / k_) * a * a / r - ((k_ + 1.0) / k_) * a);
  *value = psi;
  *slope = dg / (2.0 * psi);
}

}  // namespace pneushield
