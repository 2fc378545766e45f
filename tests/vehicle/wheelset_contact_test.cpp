// The wheelset's nonlinear wheel-rail contact against closed forms: the conical geometry with constant
// coefficients is VEHICLE.md's linear law; a cone-built geometry table gives the same forces; the flange
// spring acts beyond its clearance only; saturating laws dissipate and stay below mu N; with profiles,
// each wheel's creep forces at a table row are those of its own Hertz ellipse.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "pneushield/contact/contact_geometry.hpp"
#include "pneushield/contact/profile.hpp"
#include "pneushield/core/error.hpp"
#include "pneushield/vehicle/wheelset_contact.hpp"

namespace pneushield::vehicle {
namespace {

constexpr double kSpeed = 300.0 / 3.6;
constexpr double kWheelLoad = 65e3;

WheelsetContactParams ConicalLinear() {
  WheelsetContactParams p;
  p.conicity = 0.05;
  p.half_contact_distance_m = 0.7465;
  p.nominal_rolling_radius_m = 0.43;
  p.wheel_load_N = kWheelLoad;
  p.creep.kind = contact::CreepLawKind::kLinear;
  p.coefficients_from_hertz = false;
  p.constant_coefficients = {10.2e6, 9.4e6, 1.5e3, 2.0e2};
  return p;
}

// VEHICLE.md 2 for one wheelset (both wheels), s the travel sign.
void LinearLaw(const WheelsetContactParams& p, const WheelsetMotion& m, double s, double* fy, double* mz) {
  const auto& f = p.constant_coefficients;
  const double b0 = p.half_contact_distance_m, r0 = p.nominal_rolling_radius_m;
  const double creep = m.lateral_velocity_m_s / kSpeed - s * m.yaw_rad;
  *fy = -2 * f.f22_N * creep - 2 * f.f23_N_m * m.yaw_rate_rad_s / kSpeed;
  *mz = -2 * f.f11_N * b0 * (b0 * m.yaw_rate_rad_s / kSpeed + s * p.conicity * m.lateral_relative_m / r0) +
        2 * f.f23_N_m * creep - 2 * f.f33_N_m2 * m.yaw_rate_rad_s / kSpeed;
}

WheelsetMotion RandomMotion(std::mt19937& rng) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  WheelsetMotion m;
  m.lateral_relative_m = 5e-3 * u(rng);
  m.lateral_velocity_m_s = 0.05 * u(rng);
  m.yaw_rad = 2e-3 * u(rng);
  m.yaw_rate_rad_s = 0.05 * u(rng);
  return m;
}

TEST(WheelsetContact, ConicalGeometryWithConstantCoefficientsIsTheLinearLaw) {
  const WheelsetContact contact(ConicalLinear());
  std::mt19937 rng(11);
  for (int trial = 0; trial < 50; ++trial) {
    const WheelsetMotion m = RandomMotion(rng);
    for (double s : {1.0, -1.0}) {
      double fy, mz;
      LinearLaw(contact.params(), m, s, &fy, &mz);
      const WheelsetContactForces f = contact.Forces(m, kSpeed, s);
      // The same sums in another order: round-off of the largest term (f11 b0^2 psi'/V ~ 5e5 N m).
      EXPECT_NEAR(f.lateral_N, fy, 1e-9 * (std::abs(fy) + 1e3));
      EXPECT_NEAR(f.yaw_moment_N_m, mz, 1e-9 * (std::abs(mz) + 1e3));
    }
  }
}

TEST(WheelsetContact, ConeBuiltGeometryTableGivesTheConicalForces) {
  // Without the spin coefficients (the default train's f23 = f33 = 0): the cone's contact angle turns
  // the spin creepage by cos(atan lambda), which only the spin terms see.
  WheelsetContactParams base = ConicalLinear();
  base.constant_coefficients.f23_N_m = base.constant_coefficients.f33_N_m2 = 0.0;
  WheelsetContactParams table = base;
  contact::ContactGeometryOptions options;
  table.geometry = std::make_shared<contact::ContactGeometryTable>(
      contact::ConicalContactGeometry(0.05, 0.7465, 0.43, options));
  const WheelsetContact with_table(table), conical(base);
  std::mt19937 rng(12);
  for (int trial = 0; trial < 50; ++trial) {
    const WheelsetMotion m = RandomMotion(rng);
    const WheelsetContactForces a = with_table.Forces(m, kSpeed, 1.0), b = conical.Forces(m, kSpeed, 1.0);
    // delta r = 2 lambda y is exact on the table's grid and a cubic interpolates a line exactly; the
    // contact angle of a cone is its slope, whose normal-force components cancel between the wheels.
    EXPECT_NEAR(a.lateral_N, b.lateral_N, 1e-9 * (std::abs(b.lateral_N) + 1e3));
    EXPECT_NEAR(a.yaw_moment_N_m, b.yaw_moment_N_m, 1e-9 * (std::abs(b.yaw_moment_N_m) + 1e3));
  }
  EXPECT_DOUBLE_EQ(with_table.LateralLimit_m(), options.y_max_m);
}

TEST(WheelsetContact, ConicalFlangeActsBeyondItsClearanceOnly) {
  WheelsetContactParams p = ConicalLinear();
  p.flange = {true, 0.0075, 40e6};
  const WheelsetContact flanged(p), plain(ConicalLinear());
  for (double y : {-0.012, -0.0076, -0.007, 0.0, 0.004, 0.0075, 0.009}) {
    WheelsetMotion m;
    m.lateral_relative_m = y;
    const double extra = flanged.Forces(m, kSpeed, 1.0).lateral_N - plain.Forces(m, kSpeed, 1.0).lateral_N;
    const double expected = std::abs(y) > 0.0075 ? -40e6 * (std::abs(y) - 0.0075) * (y > 0 ? 1 : -1) : 0.0;
    EXPECT_NEAR(extra, expected, 1e-6 * (std::abs(expected) + 1.0)) << "y = " << y;
  }
}

TEST(WheelsetContact, SaturatingLawsDissipateAndStayBelowTheFrictionLimit) {
  for (contact::CreepLawKind law : {contact::CreepLawKind::kPolach, contact::CreepLawKind::kFastsim}) {
    WheelsetContactParams p = ConicalLinear();
    p.creep.kind = law;
    p.creep.friction_coefficient = 0.3;
    p.coefficients_from_hertz = true;
    const WheelsetContact contact(p);
    std::mt19937 rng(13);
    for (int trial = 0; trial < 40; ++trial) {
      WheelsetMotion m = RandomMotion(rng);
      if (trial % 2) {  // far into saturation
        m.lateral_velocity_m_s *= 20;
        m.yaw_rate_rad_s *= 20;
      }
      const WheelsetContactForces f = contact.Forces(m, kSpeed, 1.0);
      for (const WheelContactState* w : {&f.left, &f.right}) {
        // Power of the creep forces on the slip (per unit speed): forces oppose creepage.
        const double power = w->forces.longitudinal_N * w->creepage.longitudinal + w->forces.lateral_N * w->creepage.lateral +
                             w->forces.spin_moment_N_m * w->creepage.spin_1_per_m;
        EXPECT_LE(power, 1e-9 * w->normal_load_N) << contact::ToString(law) << " trial " << trial;
        const double tangential = std::hypot(w->forces.longitudinal_N, w->forces.lateral_N);
        EXPECT_LE(tangential, 0.3 * w->normal_load_N * (1 + 1e-9)) << contact::ToString(law) << " trial " << trial;
      }
    }
  }
}

TEST(WheelsetContact, ProfileRowsCarryTheirOwnHertzEllipse) {
  // S1002 on 60E1 at 1:40, Polach: at a table row the interpolated ellipse and Kalker coefficients are
  // the row's own (the cubic passes through its knots), so each wheel's forces equal Polach's on the
  // Hertz ellipse solved here from the row's curvatures.
  contact::ProfilePair pair;
  pair.wheel_left = pair.wheel_right = contact::BuiltInProfile("S1002", contact::ProfileKind::kWheel);
  pair.rail_left = pair.rail_right = contact::BuiltInProfile("60E1", contact::ProfileKind::kRail);
  pair.mounting.rail_inclination = 1.0 / 40.0;
  auto table = std::make_shared<contact::ContactGeometryTable>(
      contact::SmoothedContactGeometry(contact::ComputeContactGeometry(pair, {}), 1e-4));
  WheelsetContactParams p = ConicalLinear();
  p.geometry = table;
  p.coefficients_from_hertz = true;
  p.creep.kind = contact::CreepLawKind::kPolach;
  p.creep.friction_coefficient = 0.3;
  const WheelsetContact contact(p);
  constexpr double kRelative = 1e-12;  // the same arithmetic up to rounding
  std::mt19937 rng(14);
  for (std::size_t k = 20; k < table->rows().size() - 20; k += 37) {
    const contact::ContactGeometryRow& row = table->rows()[k];
    WheelsetMotion m = RandomMotion(rng);
    m.lateral_relative_m = row.y_m;
    const WheelsetContactForces f = contact.Forces(m, kSpeed, 1.0);
    for (bool left : {true, false}) {
      const contact::WheelContact& geometry = left ? row.left : row.right;
      const WheelContactState& wheel = left ? f.left : f.right;
      contact::HertzInput hertz;
      const double cos_g = std::cos(geometry.contact_angle_rad);
      hertz.normal_load_N = kWheelLoad / cos_g;
      hertz.wheel_rolling_curvature_1_per_m = cos_g / geometry.rolling_radius_m;
      hertz.wheel_lateral_curvature_1_per_m = geometry.wheel_curvature_1_per_m;
      hertz.rail_lateral_curvature_1_per_m = geometry.rail_curvature_1_per_m;
      contact::CreepContact expected;
      expected.normal_load_N = hertz.normal_load_N;
      expected.ellipse = contact::SolveHertz(hertz);
      if (!expected.ellipse.ok) continue;  // conformal: the contact's own fallback applies
      expected.kalker = contact::KalkerCoefficientsAt(expected.ellipse.a_m / expected.ellipse.b_m, expected.material.poisson_ratio);
      const contact::CreepForces want = contact::ComputeCreepForces(p.creep, expected, wheel.creepage, kSpeed);
      const double scale = 1e-3 * kWheelLoad + std::abs(want.lateral_N) + std::abs(want.longitudinal_N);
      EXPECT_NEAR(wheel.forces.longitudinal_N, want.longitudinal_N, kRelative * scale) << "y = " << row.y_m;
      EXPECT_NEAR(wheel.forces.lateral_N, want.lateral_N, kRelative * scale) << "y = " << row.y_m;
      EXPECT_NEAR(wheel.forces.spin_moment_N_m, want.spin_moment_N_m, kRelative * (std::abs(want.spin_moment_N_m) + 1.0))
          << "y = " << row.y_m;
    }
  }
}

TEST(WheelsetContact, RulesAreNamed) {
  WheelsetContactParams p = ConicalLinear();
  p.creep.kind = contact::CreepLawKind::kPolach;  // constant coefficients with a saturating law
  try {
    WheelsetContact contact(p);
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_EQ(std::string(e.what()),
              "vehicle.contact.creep_law = \"polach\": constant creep coefficients (f11_N, f22_N, ...) serve the linear "
              "law only; a saturating law takes its ellipse from Hertz");
  }
}

}  // namespace
}  // namespace pneushield::vehicle
