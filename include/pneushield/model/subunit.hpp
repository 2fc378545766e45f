#pragma once
// One windshield subunit: a rubber bellow (primary chamber a, volume driven by the stroke) joined by a
// throttle orifice to a rigid auxiliary chamber b, with an optional slow refill from the train's air
// supply into chamber a. Polytropic chambers, compressible orifice flow. State: pressure deviations
// from the static charge P0, [Pa - P0, Pb - P0] in Pa (deviations keep the relative tolerance meaningful
// for small strokes).
#include <string>

#include "pneushield/model/force_element.hpp"
#include "pneushield/model/gas.hpp"
#include "pneushield/model/orifice.hpp"

namespace pneushield {

// Defaults: the sizing example (README "Physics and numerics", "One subunit") (5 bar gauge, Ae0 = 0.025 m^2,
// Va0 = 0.44 L gives K_hi = n*P0*Ae0^2/Va0 ~ 1.2 MN/m per subunit, five subunits ~ 6 MN/m like an inter-car
// damper), Vb = 10*Va0, a 1.5 mm sharp orifice with Cd = 0.65, adiabatic n = 1.4, sealed.
struct SubunitParams {
  double main_volume_m3 = 0.44e-3;          // Va0, bellow volume at x = 0
  double aux_volume_m3 = 4.4e-3;            // Vb, rigid auxiliary chamber
  double effective_area_m2 = 0.025;         // Ae0
  double effective_area_slope_m = 0.0;      // a = dAe/dx
  double orifice_diameter_m = 1.5e-3;
  double discharge_coefficient = 0.65;
  double polytropic_exponent = 1.4;
  double charge_gauge_pressure_Pa = 5.0e5;
  double laminar_pressure_ratio = 0.999;
  double refill_time_constant_s = 0.0;      // 0 = sealed
  bool orifice_open = true;                 // false: no flow between the chambers (model studies only)

  // Names the field, value and rule broken (key names as in the config).
  bool IsValid(std::string* why) const;
};

class Subunit final : public ForceElement {
 public:
  // Throws InputError when params or ambient are invalid.
  Subunit(const SubunitParams& params, const Ambient& ambient, const GasProperties& gas = {});

  const SubunitParams& params() const { return params_; }
  const Ambient& ambient() const { return ambient_; }
  const GasProperties& gas() const { return gas_; }

  double charge_pressure_Pa() const { return p0_; }
  double EffectiveArea(double x) const { return ae0_ + slope_ * x; }
  double MainVolume(double x) const { return va0_ - (ae0_ * x + 0.5 * slope_ * x * x); }
  // Polytropic temperature of a chamber at absolute pressure p.
  double Temperature(double pressure_Pa) const;
  // Mass flow a -> b (kg/s) for absolute pressures; antisymmetric in the pressure difference.
  double OrificeMassFlow(double pressure_a_Pa, double pressure_b_Pa) const;
  void OrificeMassFlowDerivatives(double pressure_a_Pa, double pressure_b_Pa, double* dq_dpa,
                                  double* dq_dpb) const;
  double GasMass(double x, const double* state) const;
  double ChargedGasMass() const { return charged_mass_; }
  // Small-signal orifice conductance G0 (kg/s per Pa) of the laminar band.
  double SmallSignalConductance() const;
  // Refill restrictor conductance 1/Rs (kg/s per Pa); 0 when sealed.
  double RefillConductance() const { return refill_conductance_; }
  bool sealed() const { return refill_conductance_ == 0.0; }

  int StateSize() const override { return 2; }
  std::vector<std::string> StateNames() const override;
  void EquilibriumState(double x0, double* state) const override;
  bool Derivatives(double x, double x_dot, const double* state, double* state_dot) const override;
  bool DerivativesAndJacobian(double x, double x_dot, const double* state, double* state_dot, double* jacobian,
                              double* state_dot_at_rest) const override;
  bool StateJacobian(double x, double x_dot, const double* state, double* jacobian) const override;
  double Force(double x, const double* state) const override;
  std::vector<double> AbsoluteTolerances(double atol_Pa) const override;
  int ShootingSize() const override { return sealed() ? 1 : 2; }
  bool StateFromShooting(double x0, const double* z, double* state, double* dstate_dz) const override;
  void ShootingFromState(const double* state, double* z) const override;
  double ThrottlePressureRatio(const double* state) const override;
  void ChamberPressures(const double* state, double* pressure_a_Pa, double* pressure_b_Pa) const override;

  // Analytic parameter derivatives for every numeric subunit key except laminar_pressure_ratio:
  // main_volume_m3, aux_volume_m3, effective_area_m2, effective_area_slope_m, orifice_diameter_m,
  // discharge_coefficient, polytropic_exponent, charge_gauge_pressure_Pa, refill_time_constant_s
  // (the last is 0 for a sealed subunit: sealing is a switch, not a limit of the refill law). The
  // charge pressure moves P0 with the state (P - P0) held fixed.
  std::vector<std::string> ParameterNames() const override;
  bool DerivativesParameterJacobian(double x, double x_dot, const double* state, double* jacobian) const override;
  bool ForceParameterGradient(double x, const double* state, double* gradient) const override;
  bool ShootingStateParameterJacobian(double x0, const double* z, double* jacobian) const override;
  void ForceStateGradient(double x, const double* state, double* gradient) const override;

 private:
  // Mass flow from the upstream (higher) to the downstream side and its partial derivatives.
  void UpstreamFlow(double p_up, double p_down, double* q, double* dq_dup, double* dq_ddown) const;
  double UpstreamFlowValue(double p_up, double p_down) const;
  // d(state_dot)/d(state) from the flow and its slopes (StateJacobian and DerivativesAndJacobian);
  // area_rate = Ae(x) * x_dot.
  void ChamberJacobian(double pa, double pb, double va, double ta, double tb, double q, double dq_dpa, double dq_dpb,
                       double area_rate, double* jacobian) const;

  SubunitParams params_;
  Ambient ambient_;
  GasProperties gas_;
  OrificeFlowFunction flow_function_;
  double p0_, va0_, vb_, ae0_, slope_, n_, r_, t0_;
  double temperature_exponent_;  // (n - 1)/n
  double flow_prefactor_;        // Cd*A*P0^(e/2)/sqrt(R*T0): q = prefactor * Pu^(1 - e/2) * Psi(r)
  double flow_scale_;            // Cd*A/sqrt(R*T0): q = scale * Pu/sqrt(Tu/T0) * Psi(r), the same flow
  bool exponent_is_k_;           // n = k: r^(1/k) = r * Tu/Td, no power needed for the flow function
  double refill_conductance_;
  double charged_mass_;
};

}  // namespace pneushield
