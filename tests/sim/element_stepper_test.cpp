// ElementStepper, the FMU's step integrator: the explicit one-step path on non-stiff intervals against
// a far tighter BDF reference, the BDF path on stiff intervals, and steps that depend only on their
// inputs (what makes an FMU state rollback bit-identical).
#include "pneushield/sim/element_stepper.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>

#include "pneushield/model/maxwell_damper.hpp"
#include "pneushield/model/subunit.hpp"

namespace pneushield {
namespace {

constexpr double kStep = 1e-3;

// Linear hold of a 1 Hz, 1 mm sine, subunit k with an extra yaw-like share of a 1.3 Hz sine (distinct
// strokes), as the FMU builds the segments without input derivatives.
void Segments(double t, int count, std::vector<StrokeSegment>* segments) {
  const double w = 2.0 * M_PI, x = 1e-3;
  segments->assign(static_cast<std::size_t>(count), StrokeSegment());
  for (int k = 0; k < count; ++k) {
    const double lever = 0.3 * (k - 2);
    StrokeSegment& s = (*segments)[static_cast<std::size_t>(k)];
    s.position = x * std::sin(w * t) - lever * x * std::sin(1.3 * w * t);
    s.velocity = x * w * std::cos(w * t) - lever * x * 1.3 * w * std::cos(1.3 * w * t);
  }
}

TEST(ElementStepper, NonStiffStepsAreExplicitAndAgreeWithATightBdfReference) {
  const Subunit subunit(SubunitParams{}, Ambient{});
  const std::vector<const ForceElement*> elements(5, &subunit);
  StepperSettings fast;  // rtol 1e-9, explicit where non-stiff
  StepperSettings reference;
  reference.rtol = 1e-12;
  reference.explicit_when_nonstiff = false;
  ElementStepper a(elements, fast), b(elements, reference);
  std::vector<double> xa(10, 0.0), xb(10, 0.0);
  std::vector<StrokeSegment> segments;
  double swing = 0.0, error = 0.0;
  int explicit_steps = 0;
  const int steps = 1200;  // 1.2 periods: both flow directions, the laminar band crossed
  for (int i = 0; i < steps; ++i) {
    Segments(i * kStep, 5, &segments);
    const StepOutcome oa = a.Step(i * kStep, (i + 1) * kStep, segments.data(), xa.data(), 1e-6);
    const StepOutcome ob = b.Step(i * kStep, (i + 1) * kStep, segments.data(), xb.data(), 1e-6);
    ASSERT_TRUE(oa.ok && ob.ok) << oa.message << ob.message;
    EXPECT_EQ(ob.method, StepMethod::kBdf);
    explicit_steps += oa.method == StepMethod::kExplicit;
    for (int j = 0; j < 10; ++j) {
      swing = std::max(swing, std::abs(xb[j]));
      error = std::max(error, std::abs(xa[j] - xb[j]));
    }
  }
  // The windshield's fastest mode (orifice, ~50 1/s) is far from stiff at 1 ms: every step explicit.
  EXPECT_EQ(explicit_steps, steps);
  // rtol 1e-9 per step over 1200 steps: 1e-7 of the pressure swing bounds the accumulated error.
  const double tolerance = 1e-7;
  EXPECT_LT(error / swing, tolerance) << error << " Pa of " << swing;
}

TEST(ElementStepper, StiffIntervalsGoToBdf) {
  // A stiff series spring: |lambda| = Ks/c = 1e5 1/s, |lambda| h = 100 at 1 ms.
  MaxwellDamperParams params;
  params.law = DamperLaw::kLinear;
  params.series_stiffness_N_per_m = 1e10;
  params.damping_Ns_per_m = 1e5;
  const MaxwellDamper damper(params);
  StepperSettings bdf_only;
  bdf_only.explicit_when_nonstiff = false;
  ElementStepper a({&damper}, StepperSettings{}), b({&damper}, bdf_only);
  double xa = 0.0, xb = 0.0;
  std::vector<StrokeSegment> segments;
  for (int i = 0; i < 50; ++i) {
    Segments(i * kStep, 1, &segments);
    const StepOutcome oa = a.Step(i * kStep, (i + 1) * kStep, segments.data(), &xa, 1e-6);
    ASSERT_TRUE(b.Step(i * kStep, (i + 1) * kStep, segments.data(), &xb, 1e-6).ok);
    ASSERT_TRUE(oa.ok) << oa.message;
    EXPECT_EQ(oa.method, StepMethod::kBdf);
  }
  EXPECT_EQ(xa, xb);  // the same integration
}

TEST(ElementStepper, AStepDependsOnlyOnItsInputs) {
  const Subunit subunit(SubunitParams{}, Ambient{});
  ElementStepper stepper({&subunit, &subunit}, StepperSettings{});
  std::vector<double> state(4, 0.0);
  std::vector<StrokeSegment> segments;
  for (int i = 0; i < 300; ++i) {
    Segments(i * kStep, 2, &segments);
    ASSERT_TRUE(stepper.Step(i * kStep, (i + 1) * kStep, segments.data(), state.data(), 1e-6).ok);
  }
  const std::vector<double> saved = state;
  Segments(300 * kStep, 2, &segments);
  std::vector<double> first = saved, second = saved;
  ASSERT_TRUE(stepper.Step(0.3, 0.301, segments.data(), first.data(), 1e-6).ok);
  // Other steps in between (another interval, a fresh stepper) leave no trace in the repeated one.
  std::vector<double> other = saved;
  ASSERT_TRUE(stepper.Step(0.3, 0.305, segments.data(), other.data(), 1e-6).ok);
  ASSERT_TRUE(stepper.Step(0.3, 0.301, segments.data(), second.data(), 1e-6).ok);
  EXPECT_EQ(std::memcmp(first.data(), second.data(), first.size() * sizeof(double)), 0);
  ElementStepper fresh({&subunit, &subunit}, StepperSettings{});
  std::vector<double> third = saved;
  ASSERT_TRUE(fresh.Step(0.3, 0.301, segments.data(), third.data(), 1e-6).ok);
  EXPECT_EQ(std::memcmp(first.data(), third.data(), first.size() * sizeof(double)), 0);
  EXPECT_NE(other[0], first[0]);
}

}  // namespace
}  // namespace pneushield
