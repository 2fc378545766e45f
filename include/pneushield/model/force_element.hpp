#pragma once
// A one-port mechanical force element driven by an imposed stroke x(t): the common interface of a
// windshield subunit and of the inter-car hydraulic damper. Time, state and stroke are passed in; the
// element is immutable, so one instance can be shared by threads and embedded in a multibody code
// (integrate Derivatives() with the car-end stroke, apply Force()).
#include <string>
#include <vector>

namespace pneushield {

class ForceElement {
 public:
  virtual ~ForceElement() = default;

  virtual int StateSize() const = 0;
  virtual std::vector<std::string> StateNames() const = 0;
  // Static state at stroke x0 (the charged equilibrium).
  virtual void EquilibriumState(double x0, double* state) const = 0;
  // Returns false when the state is outside the model's domain (e.g. negative pressure); the
  // integrator then shortens its step instead of crashing.
  virtual bool Derivatives(double x, double x_dot, const double* state, double* state_dot) const = 0;
  // Row-major StateSize() x StateSize() Jacobian d(state_dot)/d(state).
  virtual bool StateJacobian(double x, double x_dot, const double* state, double* jacobian) const = 0;
  virtual double Force(double x, const double* state) const = 0;
  // Derivatives, StateJacobian (when jacobian is not null) and the derivatives at rest, x_dot = 0
  // (when state_dot_at_rest is not null), from one evaluation of the model: equal to the separate
  // calls up to rounding. The default makes the separate calls.
  virtual bool DerivativesAndJacobian(double x, double x_dot, const double* state, double* state_dot,
                                      double* jacobian, double* state_dot_at_rest) const;
  // Absolute tolerance per state component for an integrator asked for atol_Pa on pressures.
  virtual std::vector<double> AbsoluteTolerances(double atol_Pa) const = 0;

  // Periodic orbits are searched in shooting coordinates z (size ShootingSize()). A sealed chamber
  // pair conserves its gas mass, so its orbits form a family; the shooting coordinates pin the
  // charged mass and make the orbit unique.
  virtual int ShootingSize() const = 0;
  // Full state from z at stroke x0, and d(state)/dz (row-major StateSize() x ShootingSize()).
  virtual bool StateFromShooting(double x0, const double* z, double* state, double* dstate_dz) const = 0;
  virtual void ShootingFromState(const double* state, double* z) const = 0;

  // Lowest downstream/upstream pressure ratio across a throttle in this state (1 if none).
  virtual double ThrottlePressureRatio(const double* state) const { (void)state; return 1.0; }
  // Absolute chamber pressures for loop output; NaN when the element has none.
  virtual void ChamberPressures(const double* state, double* pressure_a_Pa, double* pressure_b_Pa) const;

  // Parameter derivatives, for sensitivities of loops with respect to model parameters (a fit's
  // Jacobian). Parameters are named by their config keys; an element lists only the parameters it
  // differentiates analytically (P = ParameterNames().size()); the defaults list none. All derivatives
  // are taken at fixed state (and fixed shooting coordinates z), stroke and velocity.
  virtual std::vector<std::string> ParameterNames() const { return {}; }
  // d(state_dot)/dp, row-major StateSize() x P. False outside the model's domain.
  virtual bool DerivativesParameterJacobian(double x, double x_dot, const double* state, double* jacobian) const {
    (void)x, (void)x_dot, (void)state, (void)jacobian;
    return false;
  }
  // dForce/dp (P values).
  virtual bool ForceParameterGradient(double x, const double* state, double* gradient) const {
    (void)x, (void)state, (void)gradient;
    return false;
  }
  // d(state)/dp of StateFromShooting(x0, z), row-major StateSize() x P.
  virtual bool ShootingStateParameterJacobian(double x0, const double* z, double* jacobian) const {
    (void)x0, (void)z, (void)jacobian;
    return false;
  }
  // dForce/d(state) (StateSize() values). The default differences Force() centrally.
  virtual void ForceStateGradient(double x, const double* state, double* gradient) const;
};

}  // namespace pneushield
