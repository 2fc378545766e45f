// The default train (README "The default train") and its inter-car elements against hand-derived structure and the
// closed forms of README "Small-signal (Zener) result".
#include <gtest/gtest.h>

#include <cmath>

#include "pneushield/core/error.hpp"
#include "pneushield/vehicle/train.hpp"

namespace pneushield::vehicle {
namespace {

constexpr double kSpeed = 300.0 / 3.6;

TEST(Train, DefaultHas72DofsNamedByCarBodyAndAxis) {
  const auto m = BuildTrain(TrainParams{}, kSpeed);
  EXPECT_EQ(m.DofCount(), 72);  // 3 x (6 + 2*5 + 4*2)
  EXPECT_EQ(m.InputCount(), 36);
  EXPECT_EQ(m.car_labels, (std::vector<std::string>{"T1", "M2", "T3"}));
  for (const char* name : {"T1.carbody.x", "M2.bogie1.psi", "T3.ws4.y", "M2.carbody.phi", "T3.bogie2.theta"})
    EXPECT_GE(m.DofIndex(name), 0) << name;
  EXPECT_LT(m.DofIndex("T1.bogie1.x"), 0);  // frames are held longitudinally
  EXPECT_LT(m.DofIndex("T1.ws1.z"), 0);     // wheelsets follow the track in z
  // Leading wheelset at x = l2 + l1 = 10 m; T3.ws4 at -50 - 8.75 - 1.25 = -60 m: delay 70 m / V.
  for (int i = 0; i < m.InputCount(); ++i) {
    if (m.inputs[i].name == "T3.ws4.alignment") EXPECT_NEAR(m.InputDelay(i), 70.0 / kSpeed, 1e-12);
    if (m.inputs[i].name == "T1.ws1.vertical") EXPECT_EQ(m.InputDelay(i), 0.0);
  }
  // Yaw dampers: 2 per bogie, 6 bogies; no inter-car ports with element "none".
  EXPECT_EQ(m.ports.size(), 12u);
  for (const char* out : {"M2.floor_centre.ax", "M2.floor_bogie1.ay", "T3.carbody.yaw", "T1.bogie2.az", "T1.ws3.az",
                          "J12.dx", "J23.dyaw"})
    EXPECT_GE(m.OutputIndex(out), 0) << out;
}

TEST(Train, MotorBogieCarriesExtraMassAndScaledInertia) {
  const auto m = BuildTrain(TrainParams{}, kSpeed);
  auto mass = [&](const char* dof) { return m.M(m.DofIndex(dof), m.DofIndex(dof)); };
  EXPECT_DOUBLE_EQ(mass("T1.bogie1.y"), 2280.0);
  EXPECT_DOUBLE_EQ(mass("M2.bogie1.y"), 4280.0);
  EXPECT_NEAR(mass("M2.bogie2.psi"), 2280.0 * 4280.0 / 2280.0, 1e-9);
  EXPECT_NEAR(mass("M2.bogie2.phi"), 1847.0 * 4280.0 / 2280.0, 1e-9);
  EXPECT_DOUBLE_EQ(mass("T3.ws2.psi"), 685.0);
  EXPECT_DOUBLE_EQ(mass("T3.carbody.theta"), 1666e3);
}

TEST(Train, WheelRailContactTermsAtTheWheelset) {
  // Hand: C_yy = 2 f22/V, K_y,psi = -2 f22, K_psi,y = 2 f11 b0 lambda/r0, C_psi,psi = 2 f11 b0^2/V, and
  // the alignment input enters only the yaw row (conicity term) without gravitational stiffness.
  const TrainParams p;
  const auto m = BuildTrain(p, kSpeed);
  const int y = m.DofIndex("M2.ws3.y"), w = m.DofIndex("M2.ws3.psi");
  // The primary suspension adds to the same entries; subtract it with a model at another speed and
  // check the 1/V scaling and the speed-independent terms against a conicity change instead.
  const auto m2 = BuildTrain(p, 2.0 * kSpeed);
  const double f22 = p.contact.f22_N, f11 = p.contact.f11_N, b0 = p.wheelset.half_gauge_m;
  EXPECT_NEAR(m.C(y, y) - m2.C(y, y), 2 * f22 / kSpeed - 2 * f22 / (2 * kSpeed), 1e-6 * f22 / kSpeed);
  EXPECT_NEAR(m.C(w, w) - m2.C(w, w), (2 * f11 * b0 * b0) * (1 / kSpeed - 0.5 / kSpeed), 1e-6 * f11 / kSpeed);
  TrainParams zero_conicity = p;
  zero_conicity.contact.conicity = 0.0;
  const auto m0 = BuildTrain(zero_conicity, kSpeed);
  EXPECT_NEAR(m.K(w, y) - m0.K(w, y), 2 * f11 * b0 * 0.05 / 0.43, 1e-6 * f11);
  int ua = -1;
  for (int i = 0; i < m.InputCount(); ++i)
    if (m.inputs[i].name == "M2.ws3.alignment") ua = i;
  ASSERT_GE(ua, 0);
  EXPECT_NEAR(m.F0(w, ua), 2 * f11 * b0 * 0.05 / 0.43, 1e-6 * f11);
  EXPECT_EQ(m.F0(y, ua), 0.0);
  EXPECT_EQ((m.F0.col(ua).norm() - std::abs(m.F0(w, ua))), 0.0);
  EXPECT_EQ(m.F1.col(ua).norm(), 0.0);
}

TEST(Train, GravitationalStiffnessUsesTheAxleLoad) {
  // k_g = W lambda / b0 with W = (m_c/4 + m_b/2 + m_w) g; a motor bogie's extra mass included.
  TrainParams p;
  p.contact.gravitational_stiffness = true;
  const auto on = BuildTrain(p, kSpeed);
  const auto off = BuildTrain(TrainParams{}, kSpeed);
  const double w_motor = (40840.0 / 4 + 4280.0 / 2 + 1901.8) * 9.81;
  const int y = on.DofIndex("M2.ws1.y");
  EXPECT_NEAR(on.K(y, y) - off.K(y, y), w_motor * 0.05 / 0.7465, 1e-9 * w_motor);
}

TEST(Train, LinearWindshieldEqualsTheGangwayElement) {
  // README "Checks": two x links at (+-e, h_j) with K/2, C/2 equal kx = K, cx = C, kyaw = K e^2,
  // cyaw = C e^2. The sums differ only in the order of floating-point additions.
  constexpr double kRoundOff = 1e-12;
  const double K = 3.0e6, C = 150e3, e = 1.2;
  TrainParams a;
  a.intercar.element = IntercarElement::kLinearWindshield;
  a.intercar.linear_windshield = {K, C, e};
  a.intercar.joint_height_above_cg_m = 0.4;
  TrainParams b;
  b.intercar.joint_height_above_cg_m = 0.4;
  b.intercar.gangway.k = {K, 0, 0, 0, 0, K * e * e};
  b.intercar.gangway.c = {C, 0, 0, 0, 0, C * e * e};
  const auto ma = BuildTrain(a, kSpeed), mb = BuildTrain(b, kSpeed);
  EXPECT_LT((ma.K - mb.K).norm(), kRoundOff * ma.K.norm());
  EXPECT_LT((ma.C - mb.C).norm(), kRoundOff * ma.C.norm());
  EXPECT_LT((ma.M - mb.M).norm(), kRoundOff * ma.M.norm());
  EXPECT_GT((ma.K - BuildTrain(TrainParams{}, kSpeed).K).norm(), 1e-3 * K);  // the element is there
}

TEST(Train, WindshieldStrokeIsTheApproachOfTheCarEnds) {
  TrainParams p;
  p.intercar.element = IntercarElement::kWindshield;
  const auto m = BuildTrain(p, kSpeed);
  EXPECT_EQ(m.ports.size(), 12u + 2u * 12u);
  const int x1 = m.DofIndex("T1.carbody.x"), x2 = m.DofIndex("M2.carbody.x"), w1 = m.DofIndex("T1.carbody.psi"),
            w2 = m.DofIndex("M2.carbody.psi");
  int found = 0;
  const auto positions = SubunitPositions(p);
  ASSERT_EQ(positions.size(), 12u);
  // The first subunit at the top of the circle of radius 1.2 m about (0, h_j).
  EXPECT_NEAR(positions[0][0], 0.0, 1e-15);
  EXPECT_NEAR(positions[0][1], 1.52 + 1.2, 1e-15);
  for (const Port& port : m.ports) {
    if (port.name.rfind("J12.subunit", 0) != 0) continue;
    const int k = std::stoi(port.name.substr(11)) - 1;
    const double y = positions[k][0];
    // Car M2 (behind) moving forward compresses; yaw of each car moves the point by -psi*y.
    EXPECT_DOUBLE_EQ(port.a(x2), 1.0);
    EXPECT_DOUBLE_EQ(port.a(x1), -1.0);
    EXPECT_NEAR(port.a(w2), -y, 1e-15);
    EXPECT_NEAR(port.a(w1), y, 1e-15);
    ASSERT_NE(port.element, nullptr);
    EXPECT_EQ(port.element->StateSize(), 2);
    ++found;
  }
  EXPECT_EQ(found, 12);
  EXPECT_GE(m.OutputIndex("J23.subunit12.stroke"), 0);
}

TEST(Train, SubunitLinearizationIsTheZenerClosedForm) {
  // README "Small-signal (Zener) result" with G0 written out from the orifice law (laminar band at r_lam):
  // G0 = Cd A Psi(r_lam) / (sqrt(R T0) (1 - r_lam)), Psi(r) = sqrt(2k/(k-1) (r^(2/k) - r^((k+1)/k))).
  // The state-space realisation must reproduce K*(w) to round-off (1e-10 relative).
  constexpr double kRoundOff = 1e-10;
  SubunitParams sp;  // the sizing example
  const Ambient ambient;
  const double n = sp.polytropic_exponent, k = 1.4, R = 287.05, T0 = ambient.temperature_K;
  const double P0 = ambient.pressure_Pa + sp.charge_gauge_pressure_Pa;
  const double Ae = sp.effective_area_m2, Va = sp.main_volume_m3, Vb = sp.aux_volume_m3;
  const double r = sp.laminar_pressure_ratio;
  const double psi = std::sqrt(2 * k / (k - 1) * (std::pow(r, 2 / k) - std::pow(r, (k + 1) / k)));
  const double area = M_PI / 4 * sp.orifice_diameter_m * sp.orifice_diameter_m;
  const double G0 = sp.discharge_coefficient * area * psi / (std::sqrt(R * T0) * (1 - r));
  const double k_hi = n * P0 * Ae * Ae / Va, k_lo = n * P0 * Ae * Ae / (Va + Vb);
  const double tau = Va * Vb / (G0 * n * R * T0 * (Va + Vb));
  const PortLinearization sealed = SubunitLinearization(Subunit(sp, ambient));
  EXPECT_EQ(sealed.InternalStateCount(), 1);
  for (double f : {0.05, 0.5, 1.0, 3.0, 10.0, 40.0}) {
    const std::complex<double> jwt(0, 2 * M_PI * f * tau);
    const std::complex<double> zener = k_lo + (k_hi - k_lo) * jwt / (1.0 + jwt);
    EXPECT_LT(std::abs(sealed.DynamicStiffness(2 * M_PI * f) - zener), kRoundOff * std::abs(zener)) << f;
  }
  // Refill: K* = rho0 Ae^2 jw / (jw Ca + jw Cb/(1 + jw Cb/G0) + 1/Rs), tau_s = Rs (Ca + Cb).
  sp.refill_time_constant_s = 30.0;
  const PortLinearization refill = SubunitLinearization(Subunit(sp, ambient));
  EXPECT_EQ(refill.InternalStateCount(), 2);
  const double Ca = Va / (n * R * T0), Cb = Vb / (n * R * T0), Rs = 30.0 / (Ca + Cb), rho0 = P0 / (R * T0);
  for (double f : {0.001, 0.01, 0.5, 1.0, 3.0, 10.0}) {
    const std::complex<double> jw(0, 2 * M_PI * f);
    const std::complex<double> expected = rho0 * Ae * Ae * jw / (jw * Ca + jw * Cb / (1.0 + jw * Cb / G0) + 1.0 / Rs);
    EXPECT_LT(std::abs(refill.DynamicStiffness(2 * M_PI * f) - expected), kRoundOff * std::abs(expected)) << f;
  }
}

TEST(Train, DampersElementAddsMaxwellPortsAtTheirPoints) {
  TrainParams p;
  p.intercar.element = IntercarElement::kDampers;
  IntercarDamper lateral;
  lateral.direction = 'y';
  lateral.position_m = {0.0, 2.0};
  p.intercar.dampers.push_back(lateral);
  const auto m = BuildTrain(p, kSpeed);
  EXPECT_EQ(m.ports.size(), 12u + 2u * 3u);
  for (const Port& port : m.ports) {
    if (port.name != "J12.damper3") continue;
    EXPECT_TRUE(port.lateral);
    // uy = y + psi*px - phi*pz at the car ends (px = -+L/2, pz = 2 - 1.52).
    EXPECT_DOUBLE_EQ(port.a(m.DofIndex("M2.carbody.y")), 1.0);
    EXPECT_DOUBLE_EQ(port.a(m.DofIndex("T1.carbody.y")), -1.0);
    EXPECT_NEAR(port.a(m.DofIndex("M2.carbody.psi")), 12.5, 1e-12);
    EXPECT_NEAR(port.a(m.DofIndex("T1.carbody.psi")), 12.5, 1e-12);
    EXPECT_NEAR(port.a(m.DofIndex("M2.carbody.phi")), -0.48, 1e-12);
  }
}

TEST(Train, InvalidParamsNameTheKey) {
  TrainParams p;
  p.bogie.mass_kg = -5;
  try {
    BuildTrain(p, kSpeed);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_STREQ(e.what(), "vehicle.bogie.mass_kg = -5: must be > 0");
  }
  p = TrainParams{};
  p.cars = {"T", "X"};
  try {
    BuildTrain(p, kSpeed);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_STREQ(e.what(), "vehicle.cars[1] = \"X\": unknown car type (valid: T, M)");
  }
}

}  // namespace
}  // namespace pneushield::vehicle
