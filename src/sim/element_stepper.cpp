#include "pneushield/sim/element_stepper.hpp"

#include <arkode/arkode_erkstep.h>
#include <cvodes/cvodes.h>
#include <nvector/nvector_serial.h>
#include <sundials/sundials_context.h>
#include <sunlinsol/sunlinsol_dense.h>
#include <sunmatrix/sunmatrix_dense.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <exception>

#include "cvode_flags_impl.hpp"
#include "pneushield/core/error.hpp"

namespace pneushield {
namespace {

// The explicit pair is used while |lambda| h (a Gershgorin bound of the Jacobian at the step's start
// times the interval) stays within this: well inside Dormand-Prince's real stability interval (~3.3),
// leaving room for the Jacobian to grow during the step.
constexpr double kExplicitStiffnessLimit = 1.0;
// Internal explicit steps per Step call before the call falls back to BDF (a stiff or rough interval).
constexpr long kExplicitMaxSteps = 200;

}  // namespace

struct ElementStepper::Impl {
  const ElementStepper* owner = nullptr;
  StepperSettings settings;
  SUNContext context = nullptr;
  N_Vector y = nullptr;
  N_Vector abstol = nullptr;
  SUNMatrix matrix = nullptr;
  SUNLinearSolver linear_solver = nullptr;
  void* cvode = nullptr;
  bool initialised = false;
  void* erk = nullptr;  // ARKODE ERKStep, created at the first explicit step
  // Per call.
  double t0 = 0.0;
  const StrokeSegment* segments = nullptr;
  std::vector<double> block;  // one element's Jacobian
  std::string callback_error;

  ~Impl() {
    if (erk) ERKStepFree(&erk);
    if (cvode) CVodeFree(&cvode);
    if (linear_solver) SUNLinSolFree(linear_solver);
    if (matrix) SUNMatDestroy(matrix);
    if (abstol) N_VDestroy(abstol);
    if (y) N_VDestroy(y);
    if (context) SUNContext_Free(&context);
  }

  static int Rhs(sunrealtype t, N_Vector y, N_Vector ydot, void* user_data) {
    auto* impl = static_cast<Impl*>(user_data);
    try {
      const double s = t - impl->t0;
      const double* state = N_VGetArrayPointer(y);
      double* rate = N_VGetArrayPointer(ydot);
      for (int i = 0; i < impl->owner->ElementCount(); ++i) {
        const StrokeSegment& segment = impl->segments[i];
        const int offset = impl->owner->Offset(i);
        if (!impl->owner->elements_[static_cast<std::size_t>(i)]->Derivatives(
                segment.Position(s), segment.Velocity(s), state + offset, rate + offset))
          return 1;  // outside the model's domain: CVODE retries with a shorter step
      }
      return 0;
    } catch (const std::exception& error) {
      impl->callback_error = error.what();
      return -1;
    } catch (...) {
      impl->callback_error = "unknown exception in a force element";
      return -1;
    }
  }

  static int Jacobian(sunrealtype t, N_Vector y, N_Vector, SUNMatrix jac, void* user_data, N_Vector, N_Vector,
                      N_Vector) {
    auto* impl = static_cast<Impl*>(user_data);
    try {
      const double s = t - impl->t0;
      const double* state = N_VGetArrayPointer(y);
      SUNMatZero(jac);
      for (int i = 0; i < impl->owner->ElementCount(); ++i) {
        const ForceElement& element = *impl->owner->elements_[static_cast<std::size_t>(i)];
        const StrokeSegment& segment = impl->segments[i];
        const int offset = impl->owner->Offset(i);
        const int n = element.StateSize();
        impl->block.resize(static_cast<std::size_t>(n * n));
        if (!element.StateJacobian(segment.Position(s), segment.Velocity(s), state + offset, impl->block.data()))
          return 1;
        for (int r = 0; r < n; ++r)
          for (int c = 0; c < n; ++c)
            SM_ELEMENT_D(jac, offset + r, offset + c) = impl->block[static_cast<std::size_t>(r * n + c)];
      }
      return 0;
    } catch (const std::exception& error) {
      impl->callback_error = error.what();
      return -1;
    } catch (...) {
      impl->callback_error = "unknown exception in a force element";
      return -1;
    }
  }
};

ElementStepper::ElementStepper(std::vector<const ForceElement*> elements, const StepperSettings& settings)
    : elements_(std::move(elements)), impl_(std::make_unique<Impl>()) {
  PNEUSHIELD_CHECK(!elements_.empty()) << "ElementStepper needs at least one element";
  for (const ForceElement* element : elements_) {
    PNEUSHIELD_CHECK(element != nullptr) << "null element";
    offsets_.push_back(size_);
    size_ += element->StateSize();
  }
  Impl& m = *impl_;
  m.owner = this;
  m.settings = settings;
  PNEUSHIELD_CHECK(SUNContext_Create(nullptr, &m.context) == 0) << "SUNContext_Create";
  m.y = N_VNew_Serial(size_, m.context);
  m.abstol = N_VNew_Serial(size_, m.context);
  PNEUSHIELD_CHECK(m.y && m.abstol) << "N_VNew_Serial";
  for (std::size_t i = 0; i < elements_.size(); ++i) {
    const std::vector<double> atol = elements_[i]->AbsoluteTolerances(settings.atol_Pa);
    for (std::size_t j = 0; j < atol.size(); ++j) NV_Ith_S(m.abstol, offsets_[i] + static_cast<int>(j)) = atol[j];
  }
  N_VConst(0.0, m.y);
  m.matrix = SUNDenseMatrix(size_, size_, m.context);
  m.linear_solver = SUNLinSol_Dense(m.y, m.matrix, m.context);
  m.cvode = CVodeCreate(CV_BDF, m.context);
  PNEUSHIELD_CHECK(m.matrix && m.linear_solver && m.cvode) << "SUNDIALS allocation";
}

ElementStepper::~ElementStepper() = default;

bool ElementStepper::NonStiff(double interval, const StrokeSegment* segments, const double* state) const {
  Impl& m = *impl_;
  double bound = 0.0;
  for (int i = 0; i < ElementCount(); ++i) {
    const ForceElement& element = *elements_[static_cast<std::size_t>(i)];
    const int n = element.StateSize();
    m.block.resize(static_cast<std::size_t>(n * n));
    if (!element.StateJacobian(segments[i].position, segments[i].velocity, state + offsets_[static_cast<std::size_t>(i)],
                               m.block.data()))
      return false;
    for (int r = 0; r < n; ++r) {
      double row = 0.0;
      for (int c = 0; c < n; ++c) row += std::abs(m.block[static_cast<std::size_t>(r * n + c)]);
      bound = std::max(bound, row);
    }
  }
  return std::isfinite(bound) && bound * interval <= kExplicitStiffnessLimit;
}

bool ElementStepper::StepExplicit(double t0, double t1, double* state) {
  Impl& m = *impl_;
  // Everything is set afresh for each call (ReInit clears the step and error history), so a step
  // depends only on its inputs.
  int flag = 0;
  if (!m.erk) {
    m.erk = ERKStepCreate(Impl::Rhs, t0, m.y, m.context);
    if (!m.erk) return false;
    flag = ERKStepSetUserData(m.erk, &m);
    if (flag >= 0) flag = ERKStepSVtolerances(m.erk, m.settings.rtol, m.abstol);
    if (flag >= 0) flag = ERKStepSetTableNum(m.erk, ARKODE_DORMAND_PRINCE_7_4_5);
    if (flag >= 0) flag = ERKStepSetErrHandlerFn(m.erk, [](int, const char*, const char*, char*, void*) {}, nullptr);
    if (flag < 0) {
      ERKStepFree(&m.erk);  // not half set up for the next call
      m.erk = nullptr;
      return false;
    }
  } else {
    flag = ERKStepReInit(m.erk, Impl::Rhs, t0, m.y);
  }
  if (flag >= 0) flag = ERKStepSetMaxNumSteps(m.erk, kExplicitMaxSteps);
  if (flag >= 0) flag = ERKStepSetStopTime(m.erk, t1);
  // The whole interval first: the error test shortens it when needed.
  if (flag >= 0) flag = ERKStepSetInitStep(m.erk, t1 - t0);
  if (flag < 0) return false;
  double t = t0;
  flag = ERKStepEvolve(m.erk, t1, m.y, &t, ARK_NORMAL);
  if (flag < 0 || !m.callback_error.empty()) return false;
  for (int i = 0; i < size_; ++i) state[i] = NV_Ith_S(m.y, i);
  return true;
}

StepOutcome ElementStepper::Step(double t0, double t1, const StrokeSegment* segments, double* state,
                                 double initial_step) {
  StepOutcome outcome;
  Impl& m = *impl_;
  auto fail = [&](const std::string& message) {
    outcome.ok = false;
    outcome.message = message;
    return outcome;
  };
  if (!(t1 > t0) || !std::isfinite(t0) || !std::isfinite(t1))
    return fail("step from t = " + FormatNumber(t0) + " s to " + FormatNumber(t1) + " s: the end must follow the start");
  for (int i = 0; i < size_; ++i) {
    if (!std::isfinite(state[i])) return fail("state[" + std::to_string(i) + "] = " + FormatNumber(state[i]) + " is not finite");
    NV_Ith_S(m.y, i) = state[i];
  }
  m.t0 = t0;
  m.segments = segments;
  m.callback_error.clear();
  try {
    if (m.settings.explicit_when_nonstiff && NonStiff(t1 - t0, segments, state)) {
      if (StepExplicit(t0, t1, state)) {
        outcome.method = StepMethod::kExplicit;
        long steps = 0;
        ERKStepGetNumSteps(m.erk, &steps);
        outcome.internal_steps = steps;
        return outcome;
      }
      // A failed or too long explicit attempt: BDF from the same start.
      for (int i = 0; i < size_; ++i) NV_Ith_S(m.y, i) = state[i];
      m.callback_error.clear();
    }
  } catch (const std::exception& error) {
    return fail(std::string("force element failed at the step's start: ") + error.what());
  }
  outcome.method = StepMethod::kBdf;
  auto check = [&](int flag, const char* call) {
    if (flag < 0) {
      outcome.ok = false;
      outcome.message = std::string(call) + " returned " + sim_internal::CvodeFlagName(flag);
    }
    return flag >= 0;
  };
  if (!m.initialised) {
    if (!check(CVodeInit(m.cvode, Impl::Rhs, t0, m.y), "CVodeInit") ||
        !check(CVodeSetUserData(m.cvode, &m), "CVodeSetUserData") ||
        !check(CVodeSVtolerances(m.cvode, m.settings.rtol, m.abstol), "CVodeSVtolerances") ||
        !check(CVodeSetLinearSolver(m.cvode, m.linear_solver, m.matrix), "CVodeSetLinearSolver") ||
        !check(CVodeSetJacFn(m.cvode, Impl::Jacobian), "CVodeSetJacFn") ||
        !check(CVodeSetMaxNumSteps(m.cvode, m.settings.max_steps), "CVodeSetMaxNumSteps") ||
        !check(CVodeSetErrHandlerFn(m.cvode, [](int, const char*, const char*, char*, void*) {}, nullptr),
               "CVodeSetErrHandlerFn"))
      return outcome;
    m.initialised = true;
  } else if (!check(CVodeReInit(m.cvode, t0, m.y), "CVodeReInit")) {
    return outcome;
  }
  if (!check(CVodeSetStopTime(m.cvode, t1), "CVodeSetStopTime")) return outcome;
  const double h0 = initial_step > 0.0 ? std::min(initial_step, t1 - t0) : 0.0;
  if (!check(CVodeSetInitStep(m.cvode, h0), "CVodeSetInitStep")) return outcome;
  double t = t0;
  const int flag = CVode(m.cvode, t1, m.y, &t, CV_NORMAL);
  long steps = 0;
  CVodeGetNumSteps(m.cvode, &steps);
  outcome.internal_steps = steps;
  if (!m.callback_error.empty()) return fail("force element failed at t = " + FormatNumber(t) + " s: " + m.callback_error);
  if (flag < 0)
    return fail("CVode failed between t = " + FormatNumber(t0) + " s and " + FormatNumber(t1) + " s (reached " +
                FormatNumber(t) + " s): " + sim_internal::CvodeFlagName(flag));
  for (int i = 0; i < size_; ++i) state[i] = NV_Ith_S(m.y, i);
  return outcome;
}

}  // namespace pneushield
