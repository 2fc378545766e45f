// Inter-car hydraulic damper (Maxwell element) against its closed forms.
#include <gtest/gtest.h>

#include <cmath>

#include "pneushield/model/maxwell_damper.hpp"
#include "pneushield/sim/characterize.hpp"

namespace pneushield {
namespace {

TEST(MaxwellDamper, LinearDamperMatchesClosedForm) {
  // K' = Ks w^2 t^2/(1 + w^2 t^2), C_eq = c/(1 + w^2 t^2), t = c/Ks.
  MaxwellDamperParams p;
  p.law = DamperLaw::kLinear;
  const Device device(p);
  constexpr double kTolerance = 1e-5;
  const double t = p.damping_Ns_per_m / p.series_stiffness_N_per_m;
  for (double f : {0.1, 0.25, 0.5, 1.0, 2.0, 4.0, 10.0}) {
    for (double x : {0.5e-3, 3e-3}) {
      const LoopResponse r = device.RespondSinusoid(f, x, SolverOptions{});
      ASSERT_TRUE(r.ok()) << r.message;
      const double wt2 = std::pow(2 * M_PI * f * t, 2);
      EXPECT_NEAR(r.metrics.k_storage, p.series_stiffness_N_per_m * wt2 / (1 + wt2),
                  kTolerance * p.series_stiffness_N_per_m * wt2 / (1 + wt2)) << f;
      EXPECT_NEAR(r.metrics.c_eq, p.damping_Ns_per_m / (1 + wt2), kTolerance * p.damping_Ns_per_m / (1 + wt2)) << f;
    }
  }
}

TEST(MaxwellDamper, BlowoffSoftensAtLargeStrokeAsPublished) {
  // Design notes, section 6: K' ~ 1.35, 2.6, 3.3, 4.5 MN/m at 0.25, 1, 4, 10 Hz for 3 mm, against
  // 1.41, 6.64, 8.64, 8.79 MN/m for the linear damper. The published figures have 2-3 digits: 4 %.
  const Device blowoff(MaxwellDamperParams{});
  MaxwellDamperParams linear_params;
  linear_params.law = DamperLaw::kLinear;
  const Device linear(linear_params);
  const double f[] = {0.25, 1.0, 4.0, 10.0};
  const double k_blowoff[] = {1.35e6, 2.6e6, 3.3e6, 4.5e6};
  const double k_linear[] = {1.41e6, 6.64e6, 8.64e6, 8.79e6};
  for (int i = 0; i < 4; ++i) {
    const auto b = blowoff.RespondSinusoid(f[i], 3e-3, SolverOptions{});
    const auto l = linear.RespondSinusoid(f[i], 3e-3, SolverOptions{});
    ASSERT_TRUE(b.ok()) << b.message;
    ASSERT_TRUE(l.ok()) << l.message;
    EXPECT_NEAR(b.metrics.k_storage, k_blowoff[i], 0.04 * k_blowoff[i]) << f[i];
    EXPECT_NEAR(l.metrics.k_storage, k_linear[i], 0.005 * k_linear[i]) << f[i];
  }
}

TEST(MaxwellDamper, BelowBlowoffForceTheBilinearDamperIsLinear) {
  // At 0.5 and 1 mm, Ks*X stays below the 9.81 kN blow-off force: identical to the linear damper.
  MaxwellDamperParams linear_params;
  linear_params.law = DamperLaw::kLinear;
  const Device blowoff(MaxwellDamperParams{}), linear(linear_params);
  for (double f : {0.5, 2.0, 8.0}) {
    const auto b = blowoff.RespondSinusoid(f, 1e-3, SolverOptions{});
    const auto l = linear.RespondSinusoid(f, 1e-3, SolverOptions{});
    // A failed solve leaves the metrics at 0, which would compare equal.
    ASSERT_TRUE(b.ok()) << b.message;
    ASSERT_TRUE(l.ok()) << l.message;
    EXPECT_GT(l.metrics.k_storage, 0.0) << f;
    EXPECT_GT(l.metrics.c_eq, 0.0) << f;
    EXPECT_NEAR(b.metrics.k_storage, l.metrics.k_storage, 1e-7 * l.metrics.k_storage) << f;
    EXPECT_NEAR(b.metrics.c_eq, l.metrics.c_eq, 1e-7 * l.metrics.c_eq) << f;
  }
}

TEST(MaxwellDamper, TableLawReproducesTheBilinearLaw) {
  MaxwellDamperParams table;
  table.law = DamperLaw::kTable;
  table.force_velocity_table = {{0.0, 0.0}, {0.004, 9810.0}, {0.1, 9810.0 + 49.95e3 * 0.096}};
  const Device from_table(table), bilinear(MaxwellDamperParams{});
  // Tight integration: the laws are compared, not the integrator's error at their kinks (within the
  // stated 1e-5 at the defaults, 1.7e-6 measured).
  SolverOptions tight;
  tight.rtol = 1e-10;
  for (double f : {0.5, 4.0}) {
    const auto a = from_table.RespondSinusoid(f, 3e-3, tight);
    const auto b = bilinear.RespondSinusoid(f, 3e-3, tight);
    ASSERT_TRUE(a.ok()) << a.message;
    ASSERT_TRUE(b.ok()) << b.message;
    EXPECT_NEAR(a.metrics.k_storage, b.metrics.k_storage, 1e-6 * b.metrics.k_storage) << f;
    EXPECT_NEAR(a.metrics.c_eq, b.metrics.c_eq, 1e-6 * b.metrics.c_eq) << f;
  }
}

TEST(MaxwellDamper, FusedEvaluationEqualsTheSeparateCalls) {
  // One damper-law evaluation (the explicit loop integrator's call per stage) gives exactly what
  // Derivatives, StateJacobian and Derivatives at rest give, on both sides of the blow-off and of
  // the table's kink, for each law.
  MaxwellDamperParams linear, bilinear, table;
  linear.law = DamperLaw::kLinear;
  table.law = DamperLaw::kTable;
  table.force_velocity_table = {{0.0, 0.0}, {0.004, 9810.0}, {0.1, 9810.0 + 49.95e3 * 0.096}};
  for (const MaxwellDamperParams& params : {linear, bilinear, table}) {
    const MaxwellDamper damper(params);
    for (double stretch : {-2e-3, -5e-4, -1e-6, 0.0, 3e-7, 8e-4, 5e-3}) {  // |F| = Ks*stretch, blow-off at 1.1e-3 m
      const double x = 1e-3, state[1] = {x - stretch};
      double f, jac, rest, f_fused, jac_fused, rest_fused;
      ASSERT_TRUE(damper.Derivatives(x, 0.07, state, &f));
      ASSERT_TRUE(damper.StateJacobian(x, 0.07, state, &jac));
      ASSERT_TRUE(damper.Derivatives(x, 0.0, state, &rest));
      ASSERT_TRUE(damper.DerivativesAndJacobian(x, 0.07, state, &f_fused, &jac_fused, &rest_fused));
      EXPECT_EQ(f_fused, f) << stretch;
      EXPECT_EQ(jac_fused, jac) << stretch;
      EXPECT_EQ(rest_fused, rest) << stretch;
      ASSERT_TRUE(damper.DerivativesAndJacobian(x, 0.07, state, &f_fused, nullptr, nullptr));  // outputs optional
      EXPECT_EQ(f_fused, f) << stretch;
    }
  }
}

}  // namespace
}  // namespace pneushield
