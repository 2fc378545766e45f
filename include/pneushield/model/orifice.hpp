#pragma once
// Compressible flow through a sharp orifice (Saint-Venant/Wantzel isentropic nozzle with a discharge
// coefficient), with choking below the critical pressure ratio and a laminar band near r = 1 where the
// flow function is linear in (1 - r). The band removes the infinite slope of sqrt(1 - r) at dp = 0.
namespace pneushield {

class OrificeFlowFunction {
 public:
  // laminar_pressure_ratio must lie in (critical ratio, 1).
  OrificeFlowFunction(double heat_capacity_ratio, double laminar_pressure_ratio);

  double critical_pressure_ratio() const { return critical_ratio_; }
  double laminar_pressure_ratio() const { return laminar_ratio_; }
  double choked_value() const { return psi_critical_; }
  double laminar_value() const { return psi_laminar_; }

  // Psi(r) for r = p_down/p_up in [0, 1].
  double Value(double pressure_ratio) const;
  // dPsi/dr, zero in the choked range.
  double Slope(double pressure_ratio) const;
  // Value and Slope together from one power of r (the explicit loop integrator's hot path); equal to
  // them up to rounding.
  void ValueAndSlope(double pressure_ratio, double* value, double* slope) const;
  // The same with r^(1/k) supplied by the caller (a polytropic subunit with n = k has it from its
  // chamber temperatures).
  void ValueAndSlopeFromRoot(double pressure_ratio, double root_1_over_k, double* value, double* slope) const;

 private:
  double SubsonicValue(double r) const;
  double k_;
  double critical_ratio_;
  double laminar_ratio_;
  double psi_critical_;
  double psi_laminar_;
};

double CriticalPressureRatio(double heat_capacity_ratio);

}  // namespace pneushield
