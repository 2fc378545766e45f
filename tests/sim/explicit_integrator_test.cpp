// The explicit loop integrator (Dormand-Prince 5(4) with the variational equations): a first-order
// lag under a sinusoidal stroke against its closed-form solution, sensitivity and periodic orbit;
// its stiffness test; and the hand-over of a stiff subunit orbit to CVODES BDF.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <complex>
#include <vector>

#include "sim/explicit_rk_integrator_impl.hpp"
#include "pneushield/model/subunit.hpp"
#include "pneushield/sim/periodic_steady_state.hpp"

namespace pneushield {
namespace {

// y' = -a y + b x_dot, force y: a spring in series with a dashpot, relaxing at rate a.
class LinearLag final : public ForceElement {
 public:
  LinearLag(double rate, double gain) : a_(rate), b_(gain) {}
  int StateSize() const override { return 1; }
  std::vector<std::string> StateNames() const override { return {"lag"}; }
  void EquilibriumState(double, double* state) const override { state[0] = 0.0; }
  bool Derivatives(double, double x_dot, const double* state, double* state_dot) const override {
    state_dot[0] = -a_ * state[0] + b_ * x_dot;
    return true;
  }
  bool StateJacobian(double, double, const double*, double* jacobian) const override {
    jacobian[0] = -a_;
    return true;
  }
  double Force(double, const double* state) const override { return state[0]; }
  std::vector<double> AbsoluteTolerances(double atol) const override { return {atol}; }
  int ShootingSize() const override { return 1; }
  bool StateFromShooting(double, const double* z, double* state, double* dstate_dz) const override {
    state[0] = z[0];
    dstate_dz[0] = 1.0;
    return true;
  }
  void ShootingFromState(const double* state, double* z) const override { z[0] = state[0]; }

  // The periodic orbit under x = X sin(omega t): Re(b X omega e^{i omega t}/(a + i omega)).
  double PeriodicOrbit(double t, double amplitude, double omega) const {
    const std::complex<double> response = b_ * amplitude * omega / std::complex<double>(a_, omega);
    return std::real(response * std::exp(std::complex<double>(0.0, omega * t)));
  }
  double rate() const { return a_; }

 private:
  double a_, b_;
};

constexpr double kAmplitude = 2e-3;
constexpr double kFrequency = 1.0;
constexpr double kGain = 1e7;  // lag amplitude ~ 1e4 (a force in N)

TEST(ExplicitIntegrator, LinearLagFollowsItsClosedFormWithItsSensitivity) {
  const LinearLag lag(5.0, kGain);
  const SinusoidalStroke stroke(kAmplitude, kFrequency);
  const double omega = 2.0 * M_PI * kFrequency;
  sim_internal::IntegratorSettings settings{1e-10, 1e-8, 100000};
  sim_internal::ExplicitRkIntegrator integrator(lag, settings, 1);
  std::vector<double> times;
  for (int j = 0; j <= 64; ++j) times.push_back(j / 64.0);
  const double y0 = 3000.0, s0 = 1.0;
  std::vector<double> y(times.size()), s(times.size());
  double y1 = 0.0, s1 = 0.0;
  const auto result = integrator.Integrate(
      stroke, 0.0, 1.0, &y0, &s0, times,
      [&](std::size_t j, double, const double* state, const double* sens) {
        y[j] = state[0];
        s[j] = sens[0];
      },
      &y1, &s1);
  ASSERT_TRUE(result.ok) << result.message;
  EXPECT_FALSE(result.stiff);
  // Dense output is fourth order: at rtol 1e-10 the samples stay within 1e-8 of the lag's scale.
  constexpr double kSampleAccuracy = 1e-8;
  const double scale = kGain * kAmplitude * omega / std::hypot(lag.rate(), omega);
  for (std::size_t j = 0; j < times.size(); ++j) {
    const double t = times[j];
    const double decay = std::exp(-lag.rate() * t);
    const double exact = lag.PeriodicOrbit(t, kAmplitude, omega) + (y0 - lag.PeriodicOrbit(0.0, kAmplitude, omega)) * decay;
    EXPECT_NEAR(y[j], exact, kSampleAccuracy * scale) << "t = " << t;
    EXPECT_NEAR(s[j], decay, kSampleAccuracy) << "t = " << t;  // d y(t)/d y0 = e^{-a t}
  }
  EXPECT_EQ(y1, y.back());
  EXPECT_EQ(s1, s.back());
}

TEST(ExplicitIntegrator, PeriodicOrbitOfTheLagIsTheClosedForm) {
  const LinearLag lag(5.0, kGain);
  const SinusoidalStroke stroke(kAmplitude, kFrequency);
  SolverOptions options;  // the defaults, explicit integrator
  ASSERT_EQ(options.integrator, LoopIntegratorKind::kExplicit);
  const PeriodicResponse r = SolvePeriodicSteadyState(lag, stroke, options);
  ASSERT_TRUE(r.ok()) << r.message;
  EXPECT_FALSE(r.stiff);
  // A linear map: Newton converges in one step, and its first-order corrected loop is exact.
  constexpr double kOrbitAccuracy = 1e-7;  // relative to the lag's amplitude, rtol 1e-8
  const double omega = 2.0 * M_PI * kFrequency;
  const double scale = kGain * kAmplitude * omega / std::hypot(lag.rate(), omega);
  for (std::size_t j = 0; j < r.time_s.size(); ++j)
    EXPECT_NEAR(r.force[j], lag.PeriodicOrbit(r.time_s[j], kAmplitude, omega), kOrbitAccuracy * scale) << j;
}

TEST(ExplicitIntegrator, StiffLagIsReportedNotCrawledThrough) {
  // a T = 1e5: explicit steps are held at h |a| ~ 3.3 by stability, not by accuracy.
  const LinearLag lag(1e5, kGain);
  const SinusoidalStroke stroke(kAmplitude, kFrequency);
  sim_internal::ExplicitRkIntegrator integrator(lag, {1e-8, 1e-6, 1000000}, 0);
  const double y0 = 0.0;
  double y1 = 0.0;
  const auto result = integrator.Integrate(stroke, 0.0, 1.0, &y0, nullptr, {}, nullptr, &y1, nullptr);
  EXPECT_TRUE(result.stiff);
  EXPECT_FALSE(result.ok);
  EXPECT_LT(result.steps, 1000);  // stopped early: the period would take ~3e4 steps
}

TEST(ExplicitIntegrator, StiffSubunitOrbitIsHandedToBdfWithTheSameLoop) {
  // A 20 mm orifice at 0.25 Hz: the chamber pair equalises in about a millisecond.
  SubunitParams params;
  params.orifice_diameter_m = 0.02;
  const Subunit subunit(params, Ambient{});
  const SinusoidalStroke stroke(1e-3, 0.25);
  SolverOptions explicit_options;
  SolverOptions bdf_options;
  bdf_options.integrator = LoopIntegratorKind::kBdf;
  const PeriodicResponse a = SolvePeriodicSteadyState(subunit, stroke, explicit_options);
  const PeriodicResponse b = SolvePeriodicSteadyState(subunit, stroke, bdf_options);
  ASSERT_TRUE(a.ok() && b.ok()) << a.message << b.message;
  EXPECT_TRUE(a.stiff);
  EXPECT_FALSE(b.stiff);
  constexpr double kSameLoop = 1e-5;  // the stated accuracy, relative to the largest force
  double scale = 0.0;
  for (double f : b.force) scale = std::max(scale, std::abs(f));
  for (std::size_t j = 0; j < b.force.size(); ++j) EXPECT_NEAR(a.force[j], b.force[j], kSameLoop * scale) << j;
  // The sizing example's orifice (1.5 mm) is not stiff at 1 Hz: no hand-over.
  const Subunit sizing(SubunitParams{}, Ambient{});
  const PeriodicResponse c = SolvePeriodicSteadyState(sizing, SinusoidalStroke(1e-3, 1.0), explicit_options);
  ASSERT_TRUE(c.ok()) << c.message;
  EXPECT_FALSE(c.stiff);
}

}  // namespace
}  // namespace pneushield
