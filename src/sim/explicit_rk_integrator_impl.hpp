#pragma once
// Dormand-Prince 5(4) with its fourth-order continuous extension, integrating a small ForceElement
// (a subunit has two states) together with its variational equations. For two to six unknowns the
// general BDF machinery costs far more per step than the right-hand side itself; a non-stiff orbit
// needs no Newton iteration at all. The stiffness test of Hairer & Wanner (h * |lambda| estimated from
// the last two stages) reports a stiff orbit, and the caller hands it to CVODES. Private to sim/.
#include <vector>

#include "cvode_integrator_impl.hpp"
#include "pneushield/model/force_element.hpp"
#include "pneushield/sim/excitation.hpp"

namespace pneushield::sim_internal {

class ExplicitRkIntegrator {
 public:
  ExplicitRkIntegrator(const ForceElement& element, const IntegratorSettings& settings, int sensitivity_count);

  // As CvodeIntegrator::Integrate. A stiff orbit stops early with result.stiff (and !ok).
  IntegrationResult Integrate(const Stroke& stroke, double t0, double t1, const double* state0,
                              const double* sens0, const std::vector<double>& sample_times,
                              const SampleObserver& observer, double* state1, double* sens1);

  // As CvodeIntegrator's.
  void SetParameterSources(int first_column, std::vector<int> parameter_indices, std::vector<double> scales);
  void SetFrequencySource(int column);

 private:
  // u' = F(t, u) for u = [state; sensitivity columns]. False outside the model's domain.
  bool Rhs(const Stroke& stroke, double t, const double* u, double* u_dot);
  double ErrorNorm(const double* u0, const double* u1, const double* error) const;
  double InitialStep(const Stroke& stroke, double t0, double t1, const double* u0, const double* f0);

  const ForceElement& element_;
  IntegratorSettings settings_;
  int n_;
  int ns_;
  int size_;  // n (1 + ns)
  std::vector<double> atol_;
  std::vector<double> jacobian_;
  // Parameter and frequency sources (as in CvodeIntegrator).
  int first_parameter_column_ = 0;
  int parameter_columns_ = 0;
  std::vector<int> parameter_indices_;
  std::vector<double> parameter_scales_;
  std::vector<double> parameter_jacobian_;
  int frequency_column_ = -1;
  std::vector<double> frequency_source_;
  // Work vectors, kept across calls: no allocation per step.
  std::vector<double> u_, u_new_, stage_, error_, k1_, k2_, k3_, k4_, k5_, k6_, k7_;
  std::vector<double> dense_[5];
  std::vector<double> sample_;
  const Stroke* motion_stroke_ = nullptr;  // stroke position and velocity at motion_t_
  double motion_t_ = 0.0, motion_x_ = 0.0, motion_x_dot_ = 0.0;
  double last_step_ = 0.0;  // accepted step of the previous call: the next period's first guess
};

}  // namespace pneushield::sim_internal
