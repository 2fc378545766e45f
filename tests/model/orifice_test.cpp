// Orifice flow law: choked flow against its closed form, continuity across the regime boundaries,
// antisymmetry in the pressure difference, and the analytic derivatives against finite differences.
#include <gtest/gtest.h>

#include <cmath>

#include "pneushield/model/orifice.hpp"
#include "pneushield/model/subunit.hpp"

namespace pneushield {
namespace {

constexpr double kK = 1.4;
constexpr double kR = 287.05;

TEST(OrificeFlowFunction, CriticalRatioIsTheIsentropicValue) {
  // r_c = (2/(k+1))^(k/(k-1)) = 0.52828 for k = 1.4.
  EXPECT_NEAR(CriticalPressureRatio(kK), 0.528281787717174, 1e-14);
}

TEST(OrificeFlowFunction, ChokedValueEqualsClosedForm) {
  // Choked: Psi = sqrt(k) * (2/(k+1))^((k+1)/(2(k-1))), independent of r below r_c.
  const OrificeFlowFunction psi(kK, 0.999);
  const double closed = std::sqrt(kK) * std::pow(2.0 / (kK + 1.0), (kK + 1.0) / (2.0 * (kK - 1.0)));
  for (double r : {0.0, 0.1, 0.3, 0.5, 0.528}) EXPECT_NEAR(psi.Value(r), closed, 1e-14 * closed) << r;
}

TEST(OrificeFlowFunction, ContinuousAtCriticalAndLaminarRatios) {
  const OrificeFlowFunction psi(kK, 0.995);
  constexpr double kJump = 1e-7;  // relative change allowed across a boundary for dr = 1e-12
  for (double boundary : {psi.critical_pressure_ratio(), psi.laminar_pressure_ratio()}) {
    const double below = psi.Value(boundary - 1e-12);
    const double above = psi.Value(boundary + 1e-12);
    EXPECT_NEAR(below, above, kJump * std::abs(below)) << boundary;
  }
  EXPECT_EQ(psi.Value(1.0), 0.0);
}

TEST(OrificeFlowFunction, SlopeMatchesFiniteDifferences) {
  const OrificeFlowFunction psi(kK, 0.999);
  constexpr double kTolerance = 1e-6;  // central differences with h = 1e-7 in each regime
  for (double r : {0.6, 0.8, 0.95, 0.998, 0.9995}) {
    const double h = 1e-7;
    const double fd = (psi.Value(r + h) - psi.Value(r - h)) / (2 * h);
    EXPECT_NEAR(psi.Slope(r), fd, kTolerance * std::abs(fd)) << r;
  }
  EXPECT_EQ(psi.Slope(0.4), 0.0);
}

TEST(SubunitOrifice, ChokedMassFlowEqualsClosedForm) {
  SubunitParams p;
  const Subunit s(p, Ambient{});
  const double pu = 8.0e5, pd = 2.0e5;  // r = 0.25: choked
  const double tu = s.Temperature(pu);
  const double area = M_PI * 0.25 * p.orifice_diameter_m * p.orifice_diameter_m;
  const double closed = p.discharge_coefficient * area * pu / std::sqrt(kR * tu) * std::sqrt(kK) *
                        std::pow(2.0 / (kK + 1.0), (kK + 1.0) / (2.0 * (kK - 1.0)));
  EXPECT_NEAR(s.OrificeMassFlow(pu, pd), closed, 1e-12 * closed);
}

TEST(SubunitOrifice, AntisymmetricAndContinuousThroughZero) {
  const Subunit s(SubunitParams{}, Ambient{});
  for (double dp : {1e-3, 1.0, 300.0, 5e3, 1e5, 4e5}) {
    const double pa = 6e5 + dp, pb = 6e5;
    EXPECT_EQ(s.OrificeMassFlow(pa, pb), -s.OrificeMassFlow(pb, pa)) << dp;
  }
  EXPECT_EQ(s.OrificeMassFlow(6e5, 6e5), 0.0);
  // Laminar band: flow linear in dp near zero, slope = G0 (the small-signal conductance).
  const double p0 = s.charge_pressure_Pa();
  const double q = s.OrificeMassFlow(p0 + 0.01, p0 - 0.01);
  EXPECT_NEAR(q / 0.02, s.SmallSignalConductance(), 1e-6 * s.SmallSignalConductance());
}

TEST(SubunitOrifice, FlowDerivativesMatchFiniteDifferences) {
  const Subunit s(SubunitParams{}, Ambient{});
  constexpr double kTolerance = 1e-6;
  for (auto [pa, pb] : {std::pair{6.2e5, 6.0e5}, {5.5e5, 6.1e5}, {9e5, 3e5}, {6.0001e5, 6.0e5}}) {
    double dqa, dqb;
    s.OrificeMassFlowDerivatives(pa, pb, &dqa, &dqb);
    const double h = 1e-3;
    const double fda = (s.OrificeMassFlow(pa + h, pb) - s.OrificeMassFlow(pa - h, pb)) / (2 * h);
    const double fdb = (s.OrificeMassFlow(pa, pb + h) - s.OrificeMassFlow(pa, pb - h)) / (2 * h);
    EXPECT_NEAR(dqa, fda, kTolerance * std::abs(fda) + 1e-18) << pa << " " << pb;
    EXPECT_NEAR(dqb, fdb, kTolerance * std::abs(fdb) + 1e-18) << pa << " " << pb;
  }
}

TEST(OrificeFlowFunction, ValueAndSlopeTogetherEqualTheSeparateCalls) {
  // One power of r instead of four: the same numbers up to rounding, in every regime (near r = 1 the
  // difference of powers in Psi^2 cancels, which lifts rounding to ~1e-13 of the slope).
  constexpr double kRounding = 1e-12;
  const OrificeFlowFunction psi(kK, 0.999);
  for (int i = 0; i <= 2000; ++i) {
    const double r = i / 2000.0;
    double value, slope;
    psi.ValueAndSlope(r, &value, &slope);
    EXPECT_NEAR(value, psi.Value(r), kRounding * psi.choked_value()) << r;
    EXPECT_NEAR(slope, psi.Slope(r), kRounding * std::max(1.0, std::abs(psi.Slope(r)))) << r;
  }
}

}  // namespace
}  // namespace pneushield
