#pragma once
// The integrator of the periodic-steady-state solvers: explicit Dormand-Prince for a non-stiff orbit,
// CVODES BDF once an orbit shows itself stiff (and from then on for this solve), or BDF throughout
// (solver.integrator = "bdf"). Private to sim/.
#include <memory>
#include <vector>

#include "cvode_integrator_impl.hpp"
#include "explicit_rk_integrator_impl.hpp"

namespace pneushield::sim_internal {

class LoopIntegrator {
 public:
  LoopIntegrator(const ForceElement& element, const IntegratorSettings& settings, int sensitivity_count,
                 bool explicit_first)
      : element_(element), settings_(settings), sensitivity_count_(sensitivity_count), explicit_first_(explicit_first) {
    if (explicit_first) explicit_ = std::make_unique<ExplicitRkIntegrator>(element, settings, sensitivity_count);
  }

  void SetParameterSources(int first_column, const std::vector<int>& parameter_indices,
                           const std::vector<double>& scales) {
    first_parameter_column_ = first_column;
    parameter_indices_ = parameter_indices;
    parameter_scales_ = scales;
    if (explicit_) explicit_->SetParameterSources(first_column, parameter_indices, scales);
  }
  void SetFrequencySource(int column) {
    frequency_column_ = column;
    if (explicit_) explicit_->SetFrequencySource(column);
  }

  IntegrationResult Integrate(const Stroke& stroke, double t0, double t1, const double* state0, const double* sens0,
                              const std::vector<double>& sample_times, const SampleObserver& observer, double* state1,
                              double* sens1) {
    long explicit_steps = 0;
    if (explicit_) {
      IntegrationResult result = explicit_->Integrate(stroke, t0, t1, state0, sens0, sample_times, observer, state1, sens1);
      if (!result.stiff) return result;
      // Samples already emitted are written again by BDF: observers store by index.
      explicit_steps = result.steps;
      explicit_.reset();
    }
    IntegrationResult result = Bdf().Integrate(stroke, t0, t1, state0, sens0, sample_times, observer, state1, sens1);
    result.steps += explicit_steps;
    result.handed_to_bdf = explicit_first_;
    return result;
  }

 private:
  CvodeIntegrator& Bdf() {
    if (!bdf_) {
      bdf_ = std::make_unique<CvodeIntegrator>(element_, settings_, sensitivity_count_);
      if (!parameter_indices_.empty()) bdf_->SetParameterSources(first_parameter_column_, parameter_indices_, parameter_scales_);
      if (frequency_column_ >= 0) bdf_->SetFrequencySource(frequency_column_);
    }
    return *bdf_;
  }

  const ForceElement& element_;
  IntegratorSettings settings_;
  int sensitivity_count_;
  bool explicit_first_;
  int first_parameter_column_ = 0;
  std::vector<int> parameter_indices_;
  std::vector<double> parameter_scales_;
  int frequency_column_ = -1;
  std::unique_ptr<ExplicitRkIntegrator> explicit_;
  std::unique_ptr<CvodeIntegrator> bdf_;
};

}  // namespace pneushield::sim_internal
