#include "cvode_integrator_impl.hpp"

#include <cmath>
#include <algorithm>
#include <cstdlib>

#include "cvode_flags_impl.hpp"
#include "sensitivity_rhs_impl.hpp"
#include "pneushield/core/error.hpp"

namespace pneushield::sim_internal {
CvodeIntegrator::CvodeIntegrator(const ForceElement& element, const IntegratorSettings& settings,
                                 int sensitivity_count)
    : element_(element), settings_(settings), n_(element.StateSize()), sensitivity_count_(sensitivity_count) {
  data_.element = &element;
  data_.jacobian.assign(static_cast<std::size_t>(n_ * n_), 0.0);
  data_.sens_jacobian.assign(static_cast<std::size_t>(n_ * n_), 0.0);
  data_.sens_jacobian_state.assign(static_cast<std::size_t>(n_), 0.0);
  Check(SUNContext_Create(nullptr, &context_), "SUNContext_Create");
  y_ = N_VNew_Serial(n_, context_);
  abstol_ = N_VNew_Serial(n_, context_);
  PNEUSHIELD_CHECK(y_ && abstol_) << "N_VNew_Serial";
  const std::vector<double> atol = element.AbsoluteTolerances(settings.atol_Pa);
  for (int i = 0; i < n_; ++i) {
    NV_Ith_S(abstol_, i) = atol[static_cast<std::size_t>(i)];
    NV_Ith_S(y_, i) = 0.0;
  }
  matrix_ = SUNDenseMatrix(n_, n_, context_);
  linear_solver_ = SUNLinSol_Dense(y_, matrix_, context_);
  cvode_ = CVodeCreate(CV_BDF, context_);
  PNEUSHIELD_CHECK(matrix_ && linear_solver_ && cvode_) << "SUNDIALS allocation";
  if (sensitivity_count_ > 0) {
    sens_ = N_VCloneVectorArray(sensitivity_count_, y_);
    dky_sens_ = N_VCloneVectorArray(sensitivity_count_, y_);
    PNEUSHIELD_CHECK(sens_ != nullptr && dky_sens_ != nullptr) << "N_VCloneVectorArray";
  }
  dky_ = N_VClone(y_);
  PNEUSHIELD_CHECK(dky_ != nullptr) << "N_VClone";
  sample_state_.resize(static_cast<std::size_t>(n_));
  sample_sens_.resize(static_cast<std::size_t>(n_ * sensitivity_count_));
}

CvodeIntegrator::~CvodeIntegrator() {
  if (cvode_) CVodeFree(&cvode_);
  if (linear_solver_) SUNLinSolFree(linear_solver_);
  if (matrix_) SUNMatDestroy(matrix_);
  if (sens_) N_VDestroyVectorArray(sens_, sensitivity_count_);
  if (dky_sens_) N_VDestroyVectorArray(dky_sens_, sensitivity_count_);
  if (dky_) N_VDestroy(dky_);
  if (abstol_) N_VDestroy(abstol_);
  if (y_) N_VDestroy(y_);
  if (context_) SUNContext_Free(&context_);
}

void CvodeIntegrator::Check(int flag, const char* call) const {
  PNEUSHIELD_CHECK(flag >= 0) << call << " returned " << flag;
}

int CvodeIntegrator::Rhs(sunrealtype t, N_Vector y, N_Vector ydot, void* user_data) {
  auto* data = static_cast<CallbackData*>(user_data);
  try {
    const double x = data->stroke->Position(t);
    const double x_dot = data->stroke->Velocity(t);
    return data->element->Derivatives(x, x_dot, N_VGetArrayPointer(y), N_VGetArrayPointer(ydot)) ? 0 : 1;
  } catch (...) {
    data->error = std::current_exception();
    return -1;
  }
}

int CvodeIntegrator::Jacobian(sunrealtype t, N_Vector y, N_Vector, SUNMatrix jac, void* user_data, N_Vector,
                              N_Vector, N_Vector) {
  auto* data = static_cast<CallbackData*>(user_data);
  try {
    const double x = data->stroke->Position(t);
    const double x_dot = data->stroke->Velocity(t);
    if (!data->element->StateJacobian(x, x_dot, N_VGetArrayPointer(y), data->jacobian.data())) return 1;
    const sunindextype n = SUNDenseMatrix_Rows(jac);
    for (sunindextype i = 0; i < n; ++i)
      for (sunindextype j = 0; j < n; ++j) SM_ELEMENT_D(jac, i, j) = data->jacobian[static_cast<std::size_t>(i * n + j)];
    return 0;
  } catch (...) {
    data->error = std::current_exception();
    return -1;
  }
}

int CvodeIntegrator::SensitivityRhs(int ns, sunrealtype t, N_Vector y, N_Vector, N_Vector* ys, N_Vector* ysdot,
                                    void* user_data, N_Vector, N_Vector) {
  // Initial-state sensitivities obey s' = J(t, y) s.
  auto* data = static_cast<CallbackData*>(user_data);
  try {
    const double x = data->stroke->Position(t);
    const double x_dot = data->stroke->Velocity(t);
    const int n = static_cast<int>(N_VGetLength_Serial(y));
    const double* state = N_VGetArrayPointer(y);
    const bool cached = data->sens_jacobian_valid && data->sens_jacobian_t == t &&
                        std::equal(state, state + n, data->sens_jacobian_state.begin());
    if (!cached) {
      data->sens_jacobian_valid = false;
      if (!data->element->StateJacobian(x, x_dot, state, data->sens_jacobian.data())) return 1;
      std::copy(state, state + n, data->sens_jacobian_state.begin());
      data->sens_jacobian_t = t;
      data->sens_jacobian_valid = true;
    }
    auto column = [&](int k) -> const double* { return N_VGetArrayPointer(ys[k]); };
    auto column_dot = [&](int k) { return N_VGetArrayPointer(ysdot[k]); };
    sim_internal::ApplyStateJacobian(n, data->sens_jacobian.data(), ns, column, column_dot);
    if (data->frequency_column >= 0 && data->frequency_column < ns) {
      if (!data->element->Derivatives(x, 0.0, state, data->frequency_source.data())) return 1;
      const double omega = 2.0 * M_PI / data->stroke->Period();
      sim_internal::AddFrequencySource(n, data->frequency_source.data(), omega, column_dot(data->frequency_column));
    }
    if (!data->parameter_indices.empty()) {
      if (!data->element->DerivativesParameterJacobian(x, x_dot, N_VGetArrayPointer(y),
                                                       data->parameter_jacobian.data()))
        return 1;
      sim_internal::AddParameterSources(n, data->parameter_jacobian.data(), data->parameter_count,
                                        data->parameter_indices.data(), data->parameter_scales.data(),
                                        static_cast<int>(data->parameter_indices.size()),
                                        data->first_parameter_column, ns, column_dot);
    }
    return 0;
  } catch (...) {
    data->error = std::current_exception();
    return -1;
  }
}

void CvodeIntegrator::SetParameterSources(int first_column, std::vector<int> parameter_indices,
                                          std::vector<double> scales) {
  PNEUSHIELD_CHECK(!initialised_) << "SetParameterSources after the first Integrate";
  PNEUSHIELD_CHECK(scales.size() == parameter_indices.size()) << "one scale per parameter";
  PNEUSHIELD_CHECK(first_column >= 0 &&
                   first_column + static_cast<int>(parameter_indices.size()) <= sensitivity_count_)
      << "parameter columns " << first_column << " + " << parameter_indices.size() << " exceed "
      << sensitivity_count_ << " sensitivities";
  const int columns = static_cast<int>(element_.ParameterNames().size());
  for (int p : parameter_indices) PNEUSHIELD_CHECK(p >= 0 && p < columns) << "parameter index " << p;
  data_.first_parameter_column = first_column;
  data_.parameter_count = columns;
  data_.parameter_indices = std::move(parameter_indices);
  data_.parameter_scales = std::move(scales);
  data_.parameter_jacobian.assign(static_cast<std::size_t>(n_ * columns), 0.0);
}

void CvodeIntegrator::SetFrequencySource(int column) {
  PNEUSHIELD_CHECK(!initialised_) << "SetFrequencySource after the first Integrate";
  PNEUSHIELD_CHECK(column >= 0 && column < sensitivity_count_)
      << "frequency column " << column << " of " << sensitivity_count_ << " sensitivities";
  data_.frequency_column = column;
  data_.frequency_source.assign(static_cast<std::size_t>(n_), 0.0);
}

IntegrationResult CvodeIntegrator::Integrate(const Stroke& stroke, double t0, double t1, const double* state0,
                                             const double* sens0, const std::vector<double>& sample_times,
                                             const SampleObserver& observer, double* state1, double* sens1) {
  IntegrationResult result;
  data_.stroke = &stroke;
  data_.error = nullptr;
  data_.sens_jacobian_valid = false;
  for (int i = 0; i < n_; ++i) NV_Ith_S(y_, i) = state0[i];
  for (int k = 0; k < sensitivity_count_; ++k)
    for (int i = 0; i < n_; ++i) NV_Ith_S(sens_[k], i) = sens0[k * n_ + i];

  if (!initialised_) {
    Check(CVodeInit(cvode_, Rhs, t0, y_), "CVodeInit");
    Check(CVodeSetUserData(cvode_, &data_), "CVodeSetUserData");
    Check(CVodeSVtolerances(cvode_, settings_.rtol, abstol_), "CVodeSVtolerances");
    Check(CVodeSetLinearSolver(cvode_, linear_solver_, matrix_), "CVodeSetLinearSolver");
    Check(CVodeSetJacFn(cvode_, Jacobian), "CVodeSetJacFn");
    Check(CVodeSetMaxNumSteps(cvode_, settings_.max_steps), "CVodeSetMaxNumSteps");
    Check(CVodeSetErrHandlerFn(cvode_, [](int, const char*, const char*, char*, void*) {}, nullptr),
          "CVodeSetErrHandlerFn");
    if (sensitivity_count_ > 0) {
      Check(CVodeSensInit(cvode_, sensitivity_count_, CV_STAGGERED, SensitivityRhs, sens_), "CVodeSensInit");
      if (settings_.sensitivity_rtol > 0.0) {
        std::vector<double> abstol(static_cast<std::size_t>(sensitivity_count_), settings_.sensitivity_atol);
        // The frequency column feeds only the sweep predictor: it never limits a step.
        if (data_.frequency_column >= 0) abstol[static_cast<std::size_t>(data_.frequency_column)] = 1e100;
        Check(CVodeSensSStolerances(cvode_, settings_.sensitivity_rtol, abstol.data()), "CVodeSensSStolerances");
      } else {
        Check(CVodeSensEEtolerances(cvode_), "CVodeSensEEtolerances");
      }
      // Sensitivities feed Newton and a first-order correction only; the state's error control suffices.
      Check(CVodeSetSensErrCon(cvode_, settings_.sensitivity_error_control ? SUNTRUE : SUNFALSE),
            "CVodeSetSensErrCon");
    }
    initialised_ = true;
  } else {
    Check(CVodeReInit(cvode_, t0, y_), "CVodeReInit");
    if (sensitivity_count_ > 0) Check(CVodeSensReInit(cvode_, CV_STAGGERED, sens_), "CVodeSensReInit");
  }
  Check(CVodeSetStopTime(cvode_, t1), "CVodeSetStopTime");

  std::vector<double>& sample_state = sample_state_;
  std::vector<double>& sample_sens = sample_sens_;
  N_Vector dky = dky_;
  N_Vector* dky_sens = dky_sens_;
  auto emit = [&](std::size_t index, double t, N_Vector state, N_Vector* sens) {
    for (int i = 0; i < n_; ++i) sample_state[static_cast<std::size_t>(i)] = NV_Ith_S(state, i);
    for (int k = 0; k < sensitivity_count_; ++k)
      for (int i = 0; i < n_; ++i) sample_sens[static_cast<std::size_t>(k * n_ + i)] = NV_Ith_S(sens[k], i);
    observer(index, t, sample_state.data(), sensitivity_count_ > 0 ? sample_sens.data() : nullptr);
  };

  std::size_t next = 0;
  while (next < sample_times.size() && sample_times[next] <= t0) {
    if (observer) emit(next, t0, y_, sens_);
    ++next;
  }
  double t = t0;
  long local_steps = 0;  // CV_ONE_STEP ignores CVodeSetMaxNumSteps, so the budget is kept here
  while (t < t1) {
    if (++local_steps > settings_.max_steps) {
      result.ok = false;
      result.message = "more than " + std::to_string(settings_.max_steps) + " integrator steps before t = " +
                       FormatNumber(t1) + " s (stopped at t = " + FormatNumber(t) +
                       " s): the response is leaving the model's domain";
      break;
    }
    const int flag = CVode(cvode_, t1, y_, &t, CV_ONE_STEP);
    if (data_.error) std::rethrow_exception(data_.error);
    if (flag < 0) {
      result.ok = false;
      result.message = std::string("CVode failed at t = ") + FormatNumber(t) + " s: " + sim_internal::CvodeFlagName(flag);
      break;
    }
    while (next < sample_times.size() && sample_times[next] <= t) {
      const double ts = sample_times[next];
      int f = CVodeGetDky(cvode_, ts, 0, dky);
      if (f >= 0 && sensitivity_count_ > 0) f = CVodeGetSensDky(cvode_, ts, 0, dky_sens);
      if (f < 0) {
        result.ok = false;
        result.message = std::string("CVodeGetDky failed: ") + sim_internal::CvodeFlagName(f);
        break;
      }
      if (observer) emit(next, ts, dky, dky_sens);
      ++next;
    }
    if (!result.ok) break;
  }
  long steps = 0;
  CVodeGetNumSteps(cvode_, &steps);
  result.steps = steps;
  if (result.ok) {
    for (int i = 0; i < n_; ++i) state1[i] = NV_Ith_S(y_, i);
    if (sensitivity_count_ > 0) {
      const int f = CVodeGetSens(cvode_, &t, sens_);
      if (f < 0) {
        result.ok = false;
        result.message = std::string("CVodeGetSens failed: ") + sim_internal::CvodeFlagName(f);
      } else {
        for (int k = 0; k < sensitivity_count_; ++k)
          for (int i = 0; i < n_; ++i) sens1[k * n_ + i] = NV_Ith_S(sens_[k], i);
      }
    }
  }
  return result;
}

}  // namespace pneushield::sim_internal
