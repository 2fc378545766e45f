// Subunit right-hand side: analytic Jacobian against finite differences, mass bookkeeping, and the
// mass-pinning shooting coordinates.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "pneushield/core/error.hpp"
#include "pneushield/model/subunit.hpp"

namespace pneushield {
namespace {

SubunitParams WithSlopeAndRefill() {
  SubunitParams p;
  p.effective_area_slope_m = 0.8;  // dAe/dx = 0.8 m^2/m
  p.refill_time_constant_s = 30.0;
  return p;
}

TEST(Subunit, JacobianMatchesCentralDifferences) {
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> dp(-2e5, 2e5), dx(-3e-3, 3e-3), dv(-0.05, 0.05);
  constexpr double kTolerance = 1e-6;  // relative, central differences with h = 1e-2 Pa
  for (const SubunitParams& params : {SubunitParams{}, WithSlopeAndRefill()}) {
    const Subunit s(params, Ambient{});
    for (int trial = 0; trial < 50; ++trial) {
      const double x = dx(rng), v = dv(rng);
      double y[2] = {dp(rng), dp(rng)};
      if (trial % 5 == 0) y[1] = y[0] + 10.0 * (trial % 3 - 1);  // inside the laminar band
      double jac[4];
      ASSERT_TRUE(s.StateJacobian(x, v, y, jac));
      for (int j = 0; j < 2; ++j) {
        const double h = 1e-2;
        double yp[2] = {y[0], y[1]}, ym[2] = {y[0], y[1]};
        yp[j] += h;
        ym[j] -= h;
        double fp[2], fm[2];
        ASSERT_TRUE(s.Derivatives(x, v, yp, fp));
        ASSERT_TRUE(s.Derivatives(x, v, ym, fm));
        for (int i = 0; i < 2; ++i) {
          const double fd = (fp[i] - fm[i]) / (2 * h);
          const double scale = std::abs(jac[i * 2 + 0]) + std::abs(jac[i * 2 + 1]);
          EXPECT_NEAR(jac[i * 2 + j], fd, kTolerance * scale) << "trial " << trial << " d" << i << "/d" << j;
        }
      }
    }
  }
}

TEST(Subunit, FusedEvaluationEqualsTheSeparateCalls) {
  // DerivativesAndJacobian (the explicit loop integrator's one call per stage) against Derivatives,
  // StateJacobian and Derivatives at rest, over choked, subsonic and laminar flow in both directions.
  constexpr double kRounding = 1e-12;  // relative to the row's scale
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> dp(-4e5, 4e5), dx(-3e-3, 3e-3), dv(-0.05, 0.05);
  for (const SubunitParams& params : {SubunitParams{}, WithSlopeAndRefill()}) {
    const Subunit s(params, Ambient{});
    int choked = 0, laminar = 0;
    for (int trial = 0; trial < 200; ++trial) {
      const double x = dx(rng), v = dv(rng);
      double y[2] = {dp(rng), dp(rng)};
      if (trial % 4 == 0) y[1] = y[0] + 100.0 * (trial % 3 - 1);  // inside the laminar band
      const double ratio = s.ThrottlePressureRatio(y);
      choked += ratio < 0.528;
      laminar += ratio >= params.laminar_pressure_ratio;
      double f[2], jac[4], rest[2], f_fused[2], jac_fused[4], rest_fused[2];
      ASSERT_TRUE(s.Derivatives(x, v, y, f));
      ASSERT_TRUE(s.StateJacobian(x, v, y, jac));
      ASSERT_TRUE(s.Derivatives(x, 0.0, y, rest));
      ASSERT_TRUE(s.DerivativesAndJacobian(x, v, y, f_fused, jac_fused, rest_fused));
      for (int i = 0; i < 2; ++i) {
        const double f_scale = std::abs(f[i]) + std::abs(rest[i]) + 1.0;
        EXPECT_NEAR(f_fused[i], f[i], kRounding * f_scale) << "trial " << trial;
        EXPECT_NEAR(rest_fused[i], rest[i], kRounding * f_scale) << "trial " << trial;
        const double j_scale = std::abs(jac[i * 2]) + std::abs(jac[i * 2 + 1]);
        for (int j = 0; j < 2; ++j) EXPECT_NEAR(jac_fused[i * 2 + j], jac[i * 2 + j], kRounding * j_scale) << "trial " << trial;
      }
      ASSERT_TRUE(s.DerivativesAndJacobian(x, v, y, f_fused, nullptr, nullptr));  // outputs are optional
      EXPECT_NEAR(f_fused[0], f[0], kRounding * (std::abs(f[0]) + 1.0));
    }
    EXPECT_GT(choked, 10);
    EXPECT_GT(laminar, 10);
  }
  // Outside the domain both refuse.
  const Subunit s(SubunitParams{}, Ambient{});
  double y[2] = {-7e5, 0.0}, f[2], jac[4];
  EXPECT_FALSE(s.Derivatives(0.0, 0.0, y, f));
  EXPECT_FALSE(s.DerivativesAndJacobian(0.0, 0.0, y, f, jac, nullptr));
}

TEST(Subunit, SealedMassRateIsZero) {
  // d(ma + mb)/dt = 0 exactly for the sealed pair: check with the chain rule on the RHS.
  const Subunit s(SubunitParams{}, Ambient{});
  const double x = 1.2e-3, v = 0.03;
  double y[2] = {3.0e4, -1.0e4}, ydot[2];
  ASSERT_TRUE(s.Derivatives(x, v, y, ydot));
  const double dt = 1e-6;  // central difference along the tangent: O(dt^2) error
  double yp[2] = {y[0] + dt * ydot[0], y[1] + dt * ydot[1]};
  double ym[2] = {y[0] - dt * ydot[0], y[1] - dt * ydot[1]};
  const double rate = (s.GasMass(x + v * dt, yp) - s.GasMass(x - v * dt, ym)) / (2 * dt);
  EXPECT_LT(std::abs(rate), 1e-6 * std::abs(s.OrificeMassFlow(s.charge_pressure_Pa() + y[0], s.charge_pressure_Pa() + y[1])));
}

TEST(Subunit, ShootingCoordinatesKeepTheChargedMass) {
  const Subunit s(SubunitParams{}, Ambient{});
  for (double x0 : {0.0, 2e-3, -3e-3}) {
    for (double z : {-5e4, 0.0, 8e4}) {
      double state[2], d[2];
      ASSERT_TRUE(s.StateFromShooting(x0, &z, state, d));
      EXPECT_NEAR(s.GasMass(x0, state), s.ChargedGasMass(), 1e-13 * s.ChargedGasMass());
      // dPb/dPa along the constant-mass curve against a finite difference.
      double zp = z + 1.0, zm = z - 1.0, sp[2], sm[2], dd[2];
      ASSERT_TRUE(s.StateFromShooting(x0, &zp, sp, dd));
      ASSERT_TRUE(s.StateFromShooting(x0, &zm, sm, dd));
      EXPECT_NEAR(d[1], (sp[1] - sm[1]) / 2.0, 1e-7 * std::abs(d[1]));
    }
  }
}

TEST(Subunit, InvalidParametersNameKeyValueAndRule) {
  SubunitParams p;
  p.main_volume_m3 = 0.0;
  try {
    Subunit s(p, Ambient{});
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_STREQ(e.what(), "windshield.subunit.main_volume_m3 = 0: must be > 0");
  }
  p = SubunitParams{};
  p.laminar_pressure_ratio = 0.4;
  try {
    Subunit s(p, Ambient{});
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_STREQ(e.what(), "windshield.subunit.laminar_pressure_ratio = 0.4: must lie in (r_c, 1) = (0.52828, 1)");
  }
}

}  // namespace
}  // namespace pneushield
