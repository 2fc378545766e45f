#pragma once
// Periodic steady state together with the derivatives of its force loop with respect to model
// parameters, from CVODES forward sensitivities (the exact Jacobian of a fit's residuals).
//
// Along the periodic orbit the start state moves with the parameters. With shooting coordinates z,
// y(0) = S(z, p), the shooting equation G(z, p) = P*Phi_T(S(z, p), p) - z = 0 and, for a loop sample j,
//     A_j = d y_j / d z      (sensitivities seeded with dS/dz, source-free),
//     B_j = d y_j / d p |z   (sensitivities seeded with dS/dp, source df/dp),
// the implicit function theorem gives dz*/dp = -(P*A_T - I)^-1 * P*B_T and
//     dF_j/dp = dF/dy(y_j) * (A_j * dz*/dp + B_j) + dF/dp(y_j).
// Newton on G uses the same runs (A_T is the monodromy block), so the derivatives cost one
// sensitivity-augmented period per Newton iteration, not extra solves.
#include <vector>

#include "pneushield/model/force_element.hpp"
#include "pneushield/sim/excitation.hpp"
#include "pneushield/sim/periodic_steady_state.hpp"

namespace pneushield {

struct PeriodicSensitivityResponse {
  PeriodicResponse response;  // the loop, as SolvePeriodicSteadyState gives it
  // d force_j / d p_k of the element's force at the loop samples, samples x parameters, row-major;
  // per unit of the parameter (not of its scaled value). Empty without parameters or on failure.
  std::vector<double> force_jacobian;
  // d z* / d p_k of the orbit's shooting coordinates, ShootingSize() x parameters, row-major, per
  // unit of the parameter: predicts the orbit at nearby parameters (a warm start for the next solve).
  std::vector<double> shooting_jacobian;
  int parameter_count = 0;
  bool ok() const { return response.ok(); }
};

// parameter_indices index element.ParameterNames(). parameter_scales (same size, or empty for 1):
// the sensitivity equations are solved for p_k/scale_k, which keeps their magnitude comparable to
// the state's (e.g. scale = |p| for relative sensitivities). With no parameters this is a periodic
// steady-state solve by Newton on the shooting map (falling back to SolvePeriodicSteadyState, with
// its cycling, when Newton does not settle). Numerical failure is a status, never an exception.
// max_steps_per_period: integrator steps after which a period is abandoned as leaving the model's
// domain (a period normally takes a few hundred); max_fallback_periods caps the fallback solve.
PeriodicSensitivityResponse SolvePeriodicSteadyStateWithSensitivity(const ForceElement& element, const Stroke& stroke,
                                                                    const SolverOptions& options,
                                                                    const std::vector<int>& parameter_indices,
                                                                    const std::vector<double>& parameter_scales = {},
                                                                    const std::vector<double>* warm_start = nullptr,
                                                                    long max_steps_per_period = 50000,
                                                                    int max_fallback_periods = 400);

}  // namespace pneushield
