#pragma once
// Inter-car hydraulic damper as a Maxwell element: a series stiffness Ks (oil column, rubber end joints)
// in series with a damper law Fd(v). State: the damper stroke xd (m), with Ks*(x - xd) = Fd(dxd/dt).
#include <string>
#include <utility>
#include <vector>

#include "pneushield/model/force_element.hpp"

namespace pneushield {

enum class DamperLaw { kLinear, kBilinear, kTable };
DamperLaw DamperLawFromString(const std::string& name);  // "linear", "bilinear", "table"
std::string ToString(DamperLaw law);

// Defaults: a published yaw-damper set (Ks 8.82 MN/m, 2452.5 kN s/m up to 0.004 m/s, then 49.95 kN s/m).
struct MaxwellDamperParams {
  DamperLaw law = DamperLaw::kBilinear;
  double series_stiffness_N_per_m = 8.82e6;
  double damping_Ns_per_m = 2452.5e3;              // c (linear) or c1 (below blow-off)
  double blowoff_velocity_m_per_s = 0.004;         // v0 (bilinear)
  double post_blowoff_damping_Ns_per_m = 49.95e3;  // c2 (bilinear)
  // Force-velocity table (velocity m/s, force N), strictly increasing in both; points for v >= 0 only
  // are mirrored to an odd law. Used when law == kTable.
  std::vector<std::pair<double, double>> force_velocity_table;

  bool IsValid(std::string* why) const;
};

class MaxwellDamper final : public ForceElement {
 public:
  explicit MaxwellDamper(const MaxwellDamperParams& params);  // throws InputError when invalid
  const MaxwellDamperParams& params() const { return params_; }

  // Damper force at velocity v, and its inverse (velocity for a damper force) with dv/dF.
  double DamperForce(double velocity) const;
  double DamperVelocity(double force, double* dvelocity_dforce) const;

  int StateSize() const override { return 1; }
  std::vector<std::string> StateNames() const override { return {"damper_stroke_m"}; }
  void EquilibriumState(double x0, double* state) const override { state[0] = x0; }
  bool Derivatives(double x, double x_dot, const double* state, double* state_dot) const override;
  bool StateJacobian(double x, double x_dot, const double* state, double* jacobian) const override;
  // One evaluation of the damper law for all three (the rate does not depend on x_dot).
  bool DerivativesAndJacobian(double x, double x_dot, const double* state, double* state_dot, double* jacobian,
                              double* state_dot_at_rest) const override;
  double Force(double x, const double* state) const override;
  std::vector<double> AbsoluteTolerances(double atol_Pa) const override;
  int ShootingSize() const override { return 1; }
  bool StateFromShooting(double x0, const double* z, double* state, double* dstate_dz) const override;
  void ShootingFromState(const double* state, double* z) const override { z[0] = state[0]; }

  // Analytic parameter derivatives: series_stiffness_N_per_m, damping_Ns_per_m, blowoff_velocity_m_per_s,
  // post_blowoff_damping_Ns_per_m (derivatives are 0 for parameters the law does not use; the bilinear
  // law is differentiated branch-wise, its kink at the blow-off velocity is not smoothed).
  std::vector<std::string> ParameterNames() const override;
  bool DerivativesParameterJacobian(double x, double x_dot, const double* state, double* jacobian) const override;
  bool ForceParameterGradient(double x, const double* state, double* gradient) const override;
  bool ShootingStateParameterJacobian(double x0, const double* z, double* jacobian) const override;
  void ForceStateGradient(double x, const double* state, double* gradient) const override;

 private:
  MaxwellDamperParams params_;
  std::vector<double> table_velocity_, table_force_;  // odd-extended, increasing
};

}  // namespace pneushield
