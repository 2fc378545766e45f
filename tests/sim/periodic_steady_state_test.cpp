// Finite-stroke behaviour of the nonlinear subunit: independent reference values, plateaus against the
// nonlinear gas spring, mass conservation, the closed-orifice loop, convergence in the tolerances and
// agreement of shooting with cycling.
#include <gtest/gtest.h>

#include <cmath>

#include "pneushield/sim/characterize.hpp"

namespace pneushield {
namespace {

LoopResponse Loop(const Device& device, double f, double x, const SolverOptions& options = {}) {
  LoopResponse r = device.RespondSinusoid(f, x, options);
  EXPECT_TRUE(r.ok()) << r.message;
  return r;
}

TEST(FiniteStrokeReference, MatchesIndependentModelsToThreeDigits) {
  // Two separately written models of the sizing example agree on these to 3-4 digits (README "Physics and
  // numerics", "Finite-stroke reference"): 5 bar gauge, Ae0 0.025 m^2, a = 0, Va0 0.44 L, Vb 4.4 L, d 1.5 mm, Cd 0.65, n 1.4,
  // r_lam 0.999, sealed, T0 293.15 K. Tolerance: half a unit in the table's last digit, at least 1e-3.
  struct Row {
    double x_mm, f_Hz, k_MN_per_m, c_kNs_per_m, e_J;
  };
  const Row rows[] = {{0.5, 0.5, 0.1285, 40.92, 0.1010}, {0.5, 1, 0.2920, 60.69, 0.2995},
                      {0.5, 2, 0.7495, 41.58, 0.4104},   {0.5, 4, 1.0592, 14.12, 0.2787},
                      {1, 0.5, 0.1766, 74.87, 0.7389},   {1, 1, 0.5095, 80.52, 1.5893},
                      {1, 2, 0.9452, 35.83, 1.4143},     {1, 4, 1.1275, 10.42, 0.8226},
                      {3, 0.5, 0.4273, 150.68, 13.3838}, {3, 1, 0.9000, 76.48, 13.5874},
                      {3, 2, 1.1204, 23.00, 8.1711},     {3, 4, 1.1841, 6.02, 4.2758}};
  const Device device(WindshieldParams{}, ExcitationMode::kLongitudinal);
  for (const Row& row : rows) {
    const auto m = Loop(device, row.f_Hz, row.x_mm * 1e-3).metrics;
    EXPECT_NEAR(m.k_storage / 1e6, row.k_MN_per_m, std::max(5e-5, 1e-3 * row.k_MN_per_m)) << row.x_mm << " mm " << row.f_Hz << " Hz";
    EXPECT_NEAR(m.c_eq / 1e3, row.c_kNs_per_m, std::max(5e-3, 1e-3 * row.c_kNs_per_m)) << row.x_mm << " mm " << row.f_Hz << " Hz";
    EXPECT_NEAR(m.energy_per_cycle, row.e_J, std::max(5e-5, 1e-3 * row.e_J)) << row.x_mm << " mm " << row.f_Hz << " Hz";
  }
}

// First-harmonic stiffness of the polytropic gas spring F(x) = (P(x) - Patm)*Ae(x) - preload with
// P = P0*(V0/V(x))^n, by a fine midpoint rule over the phase: the orifice-closed (V0 = Va0) and
// orifice-open (V0 = Va0 + Vb) limits of the subunit at a finite stroke.
double GasSpringStiffness(const SubunitParams& p, const Ambient& amb, double volume0, double x_amp) {
  const double p0 = amb.pressure_Pa + p.charge_gauge_pressure_Pa;
  const int n_steps = 20000;
  double b1 = 0;
  for (int j = 0; j < n_steps; ++j) {
    const double theta = 2 * M_PI * (j + 0.5) / n_steps;
    const double x = x_amp * std::sin(theta);
    const double ae = p.effective_area_m2 + p.effective_area_slope_m * x;
    const double v = volume0 - (p.effective_area_m2 * x + 0.5 * p.effective_area_slope_m * x * x);
    const double pressure = p0 * std::pow(volume0 / v, p.polytropic_exponent);
    const double force = (pressure - amb.pressure_Pa) * ae - (p0 - amb.pressure_Pa) * p.effective_area_m2;
    b1 += force * std::sin(theta);
  }
  return 2.0 * b1 / n_steps / x_amp;
}

TEST(Plateaus, StiffnessTendsToOpenAndClosedGasSprings) {
  // At 3 mm the stroke changes Va by 17 %; the gas spring's own nonlinearity raises the first-harmonic
  // stiffness by (n+1)(n+2)/8 * (Ae0*X/V0)^2 (3.0 % for K_hi, 0.03 % for K_lo) over the linear K_hi,
  // K_lo: K' must stay within that bound (x1.2 for higher orders, + 2e-3 for residual flow at 1 mHz
  // and 500 Hz). At the low plateau both chambers breathe together at equal pressure, so K' equals
  // the nonlinear spring of Va0 + Vb exactly (to 2e-3). At the high plateau the sealed orbit needs
  // zero net orifice flow per cycle, which pulls chamber a's charge below P0 and takes back most of
  // the +3 %; there only the bound applies.
  const WindshieldParams w;
  const Device device(w, ExcitationMode::kLongitudinal);
  const SubunitParams& p = w.subunit;
  const double p0 = w.ambient.pressure_Pa + p.charge_gauge_pressure_Pa;
  const double n = p.polytropic_exponent;
  for (double x : {0.5e-3, 3e-3}) {
    for (auto [f, volume] : {std::pair{0.001, p.main_volume_m3 + p.aux_volume_m3}, {500.0, p.main_volume_m3}}) {
      const double k_linear = n * p0 * p.effective_area_m2 * p.effective_area_m2 / volume;
      const double eps = p.effective_area_m2 * x / volume;
      const double bound = 1.2 * (n + 1) * (n + 2) / 8 * eps * eps + 2e-3;
      const double k = Loop(device, f, x).metrics.k_storage;
      EXPECT_LT(std::abs(k / k_linear - 1.0), bound) << x << " m, " << f << " Hz";
      if (f < 1.0) EXPECT_NEAR(k, GasSpringStiffness(p, w.ambient, volume, x), 2e-3 * k) << x << " m, " << f << " Hz";
    }
  }
}

TEST(Conservation, SealedSubunitKeepsItsGasMassOverTheLoop) {
  WindshieldParams w;
  w.subunit.effective_area_slope_m = 0.5;
  const Windshield windshield(w, ExcitationMode::kLongitudinal);  // outlives the subunit reference
  const Subunit& s = windshield.subunit();
  const Device device(w, ExcitationMode::kLongitudinal);
  const LoopResponse r = Loop(device, 1.0, 3e-3);
  constexpr double kTolerance = 1e-8;  // relative; rtol 1e-9 over one period
  const double m0 = s.ChargedGasMass();
  for (std::size_t j = 0; j < r.time_s.size(); j += 16) {
    const double pa = r.pressure_a_Pa[j], pb = r.pressure_b_Pa[j];
    const double state[2] = {pa - s.charge_pressure_Pa(), pb - s.charge_pressure_Pa()};
    EXPECT_NEAR(s.GasMass(r.loop.displacement[j], state), m0, kTolerance * m0) << j;
  }
}

TEST(Conservation, ClosedOrificeLoopEnclosesNoArea) {
  // Without flow the force is a function of x alone: the loop is a line, E = 0 up to solver error.
  for (double slope : {0.0, 0.9}) {
    WindshieldParams w;
    w.subunit.orifice_open = false;
    w.subunit.effective_area_slope_m = slope;
    const Device device(w, ExcitationMode::kLongitudinal);
    SolverOptions tight;
    tight.rtol = 1e-12;
    tight.atol_Pa = 1e-9;
    const double x = 3e-3;
    const LoopResponse r = Loop(device, 2.0, x, tight);
    const double stored_work = 0.5 * r.metrics.k_storage * x * x;
    EXPECT_LT(std::abs(r.metrics.energy_per_cycle), 1e-9 * stored_work) << "slope " << slope;
  }
}

TEST(Convergence, TighterTolerancesChangeMetricsByLessThanTheStatedAccuracy) {
  const Device device(WindshieldParams{}, ExcitationMode::kLongitudinal);
  SolverOptions tight;
  tight.rtol /= 10;
  tight.pss_tolerance /= 10;
  // The accuracy the default settings promise (tests/sim/default_tolerance_test.cpp; measured here
  // 2.1e-6 at 10 Hz, 0.5 mm).
  constexpr double kTolerance = 1e-5;
  for (double x : {0.5e-3, 3e-3}) {
    for (double f : {0.25, 1.0, 4.0, 10.0}) {
      const auto a = Loop(device, f, x).metrics;
      const auto b = Loop(device, f, x, tight).metrics;
      for (auto [u, v] : {std::pair{a.k_storage, b.k_storage}, {a.c_eq, b.c_eq}, {a.energy_per_cycle, b.energy_per_cycle},
                          {a.k_extremes, b.k_extremes}, {a.k_loss, b.k_loss}})
        EXPECT_NEAR(u, v, kTolerance * std::abs(v)) << x << " m " << f << " Hz";
    }
  }
}

TEST(Convergence, ShootingAndCyclingLandOnTheSameOrbit) {
  WindshieldParams refill;
  refill.subunit.refill_time_constant_s = 2.0;  // short, so cycling converges in a reasonable count
  // Both at the earlier, tighter settings (rtol 1e-9, pss_tolerance 1e-9), so the orbits agree far
  // below the defaults' stated 1e-5.
  SolverOptions shooting;
  shooting.rtol = 1e-9;
  shooting.pss_tolerance = 1e-9;
  for (const WindshieldParams& w : {WindshieldParams{}, refill}) {
    const Device device(w, ExcitationMode::kLongitudinal);
    SolverOptions cycling = shooting;
    cycling.method = PssMethod::kCycling;
    cycling.max_periods = 5000;
    constexpr double kTolerance = 1e-6;
    for (double f : {0.5, 3.0}) {
      const auto a = Loop(device, f, 2e-3, shooting);
      const auto b = Loop(device, f, 2e-3, cycling);
      EXPECT_NEAR(a.metrics.k_storage, b.metrics.k_storage, kTolerance * std::abs(b.metrics.k_storage)) << f;
      EXPECT_NEAR(a.metrics.c_eq, b.metrics.c_eq, kTolerance * std::abs(b.metrics.c_eq)) << f;
      EXPECT_LE(a.periods_integrated, b.periods_integrated);
    }
  }
}

// The frequency predictor with orbit slopes (cubic Hermite through the two previous orbits and their
// slopes) lands the first Newton step within the acceptance radius: only the first two loops of a
// chain need a second period (the floor is 1). The value-only predictor needs at most 2.
TEST(Sweep, WarmStartedSweepNeedsAtMost1Point2PeriodsPerLoopWithSlopes) {
  const Device device(WindshieldParams{}, ExcitationMode::kLongitudinal);
  std::vector<double> f;
  for (int i = 0; i < 30; ++i) f.push_back(0.25 * std::pow(40.0, i / 29.0));
  CharacterizationOptions options;
  ASSERT_TRUE(options.frequency_slope);  // the default
  options.frequency_slope = false;
  const auto plain = Characterize(device, f, {0.5e-3, 1e-3, 2e-3, 3e-3}, options);
  EXPECT_EQ(plain.failures, 0);
  EXPECT_LE(plain.mean_periods_per_loop(), 2.0);
  options.frequency_slope = true;
  const auto r = Characterize(device, f, {0.5e-3, 1e-3, 2e-3, 3e-3}, options);
  EXPECT_EQ(r.failures, 0);
  constexpr double kPeriodsPerLoop = 1.2;
  EXPECT_LE(r.mean_periods_per_loop(), kPeriodsPerLoop);
  // Same orbits either way: the predictor only moves the first guess.
  constexpr double kStatedAccuracy = 1e-5;
  for (std::size_t i = 0; i < r.conditions.size(); ++i)
    EXPECT_NEAR(r.conditions[i].response.metrics.k_storage, plain.conditions[i].response.metrics.k_storage,
                kStatedAccuracy * plain.conditions[i].response.metrics.k_storage);
}

// A sweep with a tenfold frequency step: the orbit predicted from 1 Hz leads the 10 Hz loop out of
// the model's domain (the designed subunit's small bellow), so that loop is solved again from the
// static state, and lands on the orbit a cold solve finds.
TEST(Sweep, FailedWarmStartIsSolvedAgainFromTheStaticState) {
  WindshieldParams params;
  params.subunit.main_volume_m3 = 0.0003407;
  params.subunit.aux_volume_m3 = 0.009659;
  params.subunit.orifice_diameter_m = 0.001049;
  const Device device(params, ExcitationMode::kLongitudinal);
  const auto r = Characterize(device, {0.25, 1.0, 10.0}, {1e-3}, CharacterizationOptions{});
  ASSERT_EQ(r.failures, 0);
  const LoopResponse& swept = r.conditions[2].response;
  const LoopResponse cold = Loop(device, 10.0, 1e-3);
  constexpr double kStatedAccuracy = 1e-5;
  EXPECT_NEAR(swept.metrics.k_storage, cold.metrics.k_storage, kStatedAccuracy * cold.metrics.k_storage);
  EXPECT_NEAR(swept.metrics.c_eq, cold.metrics.c_eq, kStatedAccuracy * cold.metrics.c_eq);
}

TEST(Sweep, ThreadCountDoesNotChangeResults) {
  const Device device(WindshieldParams{}, ExcitationMode::kLongitudinal);
  CharacterizationOptions one, two;
  two.threads = 2;
  const std::vector<double> f = {0.3, 0.7, 1.5, 3.0, 6.0};
  const auto a = Characterize(device, f, {0.5e-3, 1e-3, 3e-3}, one);
  const auto b = Characterize(device, f, {0.5e-3, 1e-3, 3e-3}, two);
  // Failed conditions carry zero metrics on both sides and would compare equal: none may fail.
  ASSERT_EQ(a.failures, 0);
  ASSERT_EQ(b.failures, 0);
  ASSERT_EQ(a.conditions.size(), 15u);
  ASSERT_EQ(a.conditions.size(), b.conditions.size());
  for (std::size_t i = 0; i < a.conditions.size(); ++i) {
    ASSERT_TRUE(a.conditions[i].response.ok()) << a.conditions[i].response.message;
    ASSERT_TRUE(b.conditions[i].response.ok()) << b.conditions[i].response.message;
    EXPECT_GT(a.conditions[i].response.metrics.k_storage, 0.0);
    EXPECT_EQ(a.conditions[i].response.metrics.k_storage, b.conditions[i].response.metrics.k_storage);
    EXPECT_EQ(a.conditions[i].response.metrics.c_eq, b.conditions[i].response.metrics.c_eq);
  }
}

// Samples are kept for every loop with keep_loops, for the chosen ones only with keep_loop, and the
// kept loops are the same samples either way (dropping is after the solve).
TEST(Sweep, OnlyTheChosenLoopsKeepTheirSamples) {
  const Device device(WindshieldParams{}, ExcitationMode::kLongitudinal);
  const std::vector<double> f = {0.3, 1.5, 6.0};
  CharacterizationOptions all, chosen;
  all.keep_loops = true;
  chosen.keep_loop = {false, true, false, true};  // 2 x 3 conditions, amplitude-major; shorter is "no"
  const auto a = Characterize(device, f, {1e-3, 3e-3}, all);
  const auto b = Characterize(device, f, {1e-3, 3e-3}, chosen);
  ASSERT_EQ(a.failures, 0);
  ASSERT_EQ(b.failures, 0);
  for (std::size_t i = 0; i < a.conditions.size(); ++i) {
    const LoopResponse& full = a.conditions[i].response;
    const LoopResponse& maybe = b.conditions[i].response;
    EXPECT_FALSE(full.loop.force.empty());
    EXPECT_EQ(maybe.metrics.k_storage, full.metrics.k_storage) << i;
    if (i == 1 || i == 3) {
      EXPECT_EQ(maybe.loop.force, full.loop.force) << i;
      EXPECT_EQ(maybe.loop.displacement, full.loop.displacement) << i;
    } else {
      EXPECT_TRUE(maybe.loop.force.empty()) << i;
      EXPECT_TRUE(maybe.time_s.empty()) << i;
    }
  }
}

TEST(SampledStroke, PeriodicSplineStrokeReproducesTheSinusoidLoop) {
  // A measured (sampled) stroke of one period, interpolated by a periodic cubic spline, gives the
  // sinusoid's loop: 512 samples per period put the spline error near 1e-9 of the stroke.
  const Device device(WindshieldParams{}, ExcitationMode::kLongitudinal);
  const double f = 1.5, x = 2e-3;
  std::vector<double> t, s;
  for (int j = 0; j < 512; ++j) {
    t.push_back(j / (512 * f));
    s.push_back(x * std::sin(2 * M_PI * f * t.back()));
  }
  const SampledStroke sampled(t, s, 1.0 / f);
  SolverOptions options;
  const LoopResponse a = device.RespondSinusoid(f, x, options);
  const LoopResponse b = device.Respond(sampled, options);
  ASSERT_TRUE(b.ok()) << b.message;
  PeriodicLoop loop = b.loop;
  loop.amplitude = x;
  loop.frequency_Hz = f;
  // The spline is the sinusoid to ~1e-9, so the loop energy may use the exact-sinusoid rule, as the
  // sinusoid's own loop does; the closed trapezoid would differ from it by its (2 pi/M)^2/6 bias.
  loop.exact_sinusoid = true;
  const auto m = ComputeLoopMetrics(loop);
  EXPECT_NEAR(m.k_storage, a.metrics.k_storage, 1e-6 * a.metrics.k_storage);
  EXPECT_NEAR(m.c_eq, a.metrics.c_eq, 1e-6 * a.metrics.c_eq);
}

TEST(Failure, ExtremeStrokeIsAStatusNotACrash) {
  // A 3 mm stroke into a 0.05 L bellow with 0.025 m^2 area empties the chamber volume.
  WindshieldParams w;
  w.subunit.main_volume_m3 = 0.05e-3;
  const Device device(w, ExcitationMode::kLongitudinal);
  const LoopResponse r = device.RespondSinusoid(1.0, 3e-3, SolverOptions{});
  EXPECT_FALSE(r.ok());
  EXPECT_FALSE(r.message.empty());
}

}  // namespace
}  // namespace pneushield
