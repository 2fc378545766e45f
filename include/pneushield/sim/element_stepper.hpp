#pragma once
// Step-by-step integration of several force elements' states over short intervals, for co-simulation
// (the FMU): each Step restarts the integrator from the given state, so a step depends only on its
// inputs (state, strokes, interval) and a saved state can be stepped again with identical results.
// Every element's state is integrated in one system; the SUNDIALS handles stay private to sim/.
//
// A restarted BDF method starts at order 1 with a tiny step and needs 10-20 internal steps to cross
// a 1 ms interval at rtol 1e-9. When the interval is non-stiff (|lambda| h <= 1 for a Gershgorin bound
// of the Jacobian at its start), an explicit Dormand-Prince 5(4) pair (ARKODE ERKStep, same error
// control and tolerances) tries the whole interval in one step instead, about 7 evaluations; stiff
// intervals, and explicit attempts that fail or take too many steps, go to CVODE's BDF.
#include <memory>
#include <string>
#include <vector>

#include "pneushield/model/force_element.hpp"

namespace pneushield {

struct StepperSettings {
  double rtol = 1e-9;
  double atol_Pa = 1e-6;
  long max_steps = 100000;  // internal steps per Step call
  bool explicit_when_nonstiff = true;  // false: always CVODE BDF
};

enum class StepMethod { kExplicit, kBdf };

// An element's stroke over one step, a cubic in the time s since the step's start.
struct StrokeSegment {
  double position = 0.0, velocity = 0.0, acceleration = 0.0, jerk = 0.0;
  double Position(double s) const { return position + s * (velocity + s * (0.5 * acceleration + s * jerk / 6.0)); }
  double Velocity(double s) const { return velocity + s * (acceleration + 0.5 * s * jerk); }
};

struct StepOutcome {
  bool ok = true;
  std::string message;  // names the failing call or element state when !ok
  long internal_steps = 0;
  StepMethod method = StepMethod::kBdf;  // what integrated the step
};

class ElementStepper {
 public:
  // The elements must outlive the stepper.
  ElementStepper(std::vector<const ForceElement*> elements, const StepperSettings& settings);
  ~ElementStepper();
  ElementStepper(const ElementStepper&) = delete;
  ElementStepper& operator=(const ElementStepper&) = delete;

  int StateSize() const { return size_; }
  int ElementCount() const { return static_cast<int>(elements_.size()); }
  // Offset of element i's state in the stacked state vector.
  int Offset(int i) const { return offsets_[static_cast<std::size_t>(i)]; }

  // Integrates the stacked state (StateSize() values, in/out) from t0 to t1 > t0, element i under
  // segments[i]. On failure the state is left unchanged and the outcome says why; nothing is thrown for
  // a numerical failure or an exception raised inside an element. initial_step: the first internal step
  // to try (error control still applies); 0 lets CVODE estimate one, which costs several evaluations.
  StepOutcome Step(double t0, double t1, const StrokeSegment* segments, double* state, double initial_step = 0.0);

 private:
  bool NonStiff(double interval, const StrokeSegment* segments, const double* state) const;
  bool StepExplicit(double t0, double t1, double* state);

  struct Impl;
  std::vector<const ForceElement*> elements_;
  std::vector<int> offsets_;
  int size_ = 0;
  std::unique_ptr<Impl> impl_;
};

}  // namespace pneushield
