// Nonlinear running stability against known answers (CONTACT.md 9): on a bogie with a cone and no
// flange the ramp-down's limit cycle dies at the eigenvalue critical speed; with a flange the limit
// cycle is bounded near the clearance above it, and the bifurcation diagram by continuation keeps it
// there, loses it below the fold and folds where the ramp-down's motion dies; EN 14363's helpers
// against closed forms.
#include <gtest/gtest.h>

#include <cmath>

#include "pneushield/vehicle/eigen_analysis.hpp"
#include "pneushield/vehicle/multibody_builder.hpp"
#include "pneushield/vehicle/running_stability.hpp"
#include "pneushield/vehicle/wheelset_contact.hpp"

namespace pneushield::vehicle {
namespace {

using V3 = Eigen::Vector3d;
constexpr double kWheelLoad = 60e3;

// One bogie frame on a yaw- and lateral-sprung secondary to the ground, two wheelsets in primary
// springs: a classic hunting model whose critical speed is a few hundred km/h at conicity 0.15.
LinearTrainModel Bogie(double speed_m_s, const ConicalFlange& flange) {
  MultibodyBuilder mb;
  const int frame = mb.AddBody("bogie", BogieFrameRole(0, CarType::kTrailer, 1), 2500, V3(1800, 1200, 2400), V3(0, 0, 0.5), {Axis::kY, Axis::kYaw});
  ContactLaw law;
  law.conicity = 0.15;
  law.f11_N = law.f22_N = 8e6;
  WheelsetContactParams nonlinear;
  nonlinear.conicity = law.conicity;
  nonlinear.flange = flange;
  nonlinear.wheel_load_N = kWheelLoad;
  nonlinear.creep.kind = contact::CreepLawKind::kLinear;
  nonlinear.coefficients_from_hertz = false;
  nonlinear.constant_coefficients = {law.f11_N, law.f22_N, 0.0, 0.0};
  const auto contact = std::make_shared<const WheelsetContact>(nonlinear);
  for (int w = 0; w < 2; ++w) {
    const double x = w == 0 ? 1.25 : -1.25;
    const std::string name = "ws" + std::to_string(w + 1);
    const int body = mb.AddBody(name, WheelsetRole(0, CarType::kTrailer, w + 1, w), 1800, V3(700, 0, 700), V3(x, 0, 0.43), {Axis::kY, Axis::kYaw});
    const int alignment = mb.AddInput(name + ".alignment", w, TrackComponent::kAlignment, x);
    mb.AddWheelRailContact(body, law, alignment, contact);
    for (double side : {1.0, -1.0}) {
      const V3 p(x, side * 1.0, 0.43);
      mb.AddLink(frame, p, body, p, Axis::kX, 4e6, 0.0);
      mb.AddLink(frame, p, body, p, Axis::kY, 4e6, 0.0);
    }
  }
  mb.AddLink(frame, V3(0, 0, 0.5), kGround, V3(0, 0, 0.5), Axis::kY, 0.3e6, 30e3);
  for (double side : {1.0, -1.0})
    mb.AddLink(frame, V3(0, side * 1.2, 0.5), kGround, V3(0, side * 1.2, 0.5), Axis::kX, 0.2e6, 40e3);
  return mb.Finalize(speed_m_s);
}

double EigenCriticalSpeed_km_h() {
  CriticalSpeedOptions options;
  options.max_m_s = 800 / 3.6;
  const CriticalSpeedResult r = FindCriticalSpeed([](double v) { return Bogie(v, {}); }, options);
  EXPECT_TRUE(r.found && !r.unstable_at_start) << r.message;
  return r.speed_m_s * 3.6;
}

RampDownOptions Ramp(double start, double end) {
  RampDownOptions o;
  o.speed_start_km_h = start;
  o.speed_end_km_h = end;
  o.deceleration_km_h_per_s = 5.0;
  o.initial_lateral_m = 0.004;
  o.threshold_m = 2e-4;
  o.time.sample_rate_Hz = 100.0;
  o.time.rtol = 1e-6;
  // A cone without a flange only stays on its "track" by its own stability: give the unbounded linear
  // limit cycle room before it decays.
  o.time.wheelset_lateral_limit_m = 1.0;
  return o;
}

TEST(RampDown, WithAConeAndNoFlangeTheMotionDiesAtTheEigenCriticalSpeed) {
  const double critical = EigenCriticalSpeed_km_h();
  ASSERT_GT(critical, 150.0);
  ASSERT_LT(critical, 600.0);
  // Start 40 km/h above it: the disturbance grows, then decays once the speed passes the critical one.
  const LinearTrainModel model = Bogie(critical / 3.6, {});
  RampDownOptions options = Ramp(critical + 40, critical - 60);
  // Unbounded linear growth for 8 s above critical would leave any table: start small.
  options.initial_lateral_m = 1e-4;
  options.threshold_m = 1e-5;
  const RampDownResult r = RampDown(model, options);
  ASSERT_TRUE(r.ok) << r.message;
  // Linear: the envelope grows while the least-damped mode's zeta < 0 and decays after, so its peak
  // is where zeta crosses 0 — the eigenvalue critical speed — lagging by the envelope window (1 s at
  // 5 km/h per s: 5 km/h) plus the mode's period.
  double peak = 0.0, peak_speed = 0.0;
  for (std::size_t w = 0; w < r.envelope_m.size(); ++w)
    for (std::size_t k = 0; k < r.speed_km_h.size(); ++k)
      if (r.envelope_m[w][k] > peak) {
        peak = r.envelope_m[w][k];
        peak_speed = r.speed_km_h[k];
      }
  EXPECT_GT(peak, options.initial_lateral_m);  // it grew above the critical speed
  EXPECT_NEAR(peak_speed, critical - 3.0, 4.0);
  // The motion dies below it: the ramp-down's nonlinear critical speed lies below the linear one.
  ASSERT_TRUE(r.critical_speed_km_h) << "the motion never died";
  EXPECT_LT(*r.critical_speed_km_h, critical);
  EXPECT_EQ(r.wheelsets.size(), 2u);
  EXPECT_EQ(r.envelope_m.size(), 2u);
  EXPECT_EQ(r.envelope_m[0].size(), r.speed_km_h.size());
}

TEST(RampDown, ADecayingStartTransientIsNoCriticalSpeed) {
  // Below its eigen critical speed the linear cone has no limit cycle at all: a start disturbance decays,
  // however long it stays above the threshold. The ramp must report neither hunting at the start nor a
  // critical speed (the former rule, "above the threshold two windows after the start", took the decay's
  // crossing for one).
  const double critical = EigenCriticalSpeed_km_h();
  const LinearTrainModel model = Bogie(critical / 3.6, {});
  RampDownOptions options = Ramp(critical - 20, critical - 80);
  options.threshold_m = 1e-6;
  const RampDownResult r = RampDown(model, options);
  ASSERT_TRUE(r.ok) << r.message;
  // The transient is still above the threshold well after the first two windows (10 km/h at 5 km/h/s).
  std::size_t last_above = 0;
  for (const auto& e : r.envelope_m)
    for (std::size_t k = 0; k < e.size(); ++k)
      if (e[k] >= options.threshold_m) last_above = std::max(last_above, k);
  ASSERT_GT(r.speed_km_h.front() - r.speed_km_h[last_above], 15.0) << "the transient died too soon to test";
  EXPECT_FALSE(r.hunting_at_start);
  EXPECT_FALSE(r.critical_speed_km_h) << *r.critical_speed_km_h;
}

TEST(RampDown, WithAFlangeTheLimitCycleIsBoundedNearTheClearanceAboveTheCriticalSpeed) {
  const double critical = EigenCriticalSpeed_km_h();
  const ConicalFlange flange{true, 0.006, 40e6};
  const LinearTrainModel model = Bogie(critical / 3.6, flange);
  BifurcationOptions options;
  options.speeds_km_h = {critical + 60};
  options.disturbances_m = {0.006};
  options.duration_s = 8.0;
  options.settle_window_s = 2.0;
  options.time.sample_rate_Hz = 200.0;
  options.time.rtol = 1e-6;
  options.threads = 1;
  const std::vector<BifurcationPoint> points = BifurcationDiagram(model, options);
  ASSERT_EQ(points.size(), 1u);
  ASSERT_TRUE(points[0].ok) << points[0].message;
  // Above the linear critical speed the motion grows until the flange's 40 MN/m stops it: the limit
  // cycle's amplitude is the clearance plus the flange's deflection under the guiding force (up to a
  // hundred kN with the unsaturated linear creep law: < 2.5 mm).
  EXPECT_GT(points[0].amplitude_m, 0.9 * flange.clearance_m);
  EXPECT_LT(points[0].amplitude_m, flange.clearance_m + 2.5e-3);
  // Below the critical speed the same disturbance decays.
  options.speeds_km_h = {critical - 60};
  const std::vector<BifurcationPoint> below = BifurcationDiagram(model, options);
  ASSERT_TRUE(below[0].ok) << below[0].message;
  EXPECT_LT(below[0].amplitude_m, 1e-3);
}

// The flange bogie's bifurcation options: short runs at 200 Hz, one thread.
BifurcationOptions FlangeBifurcation(std::vector<double> speeds, BifurcationMethod method) {
  BifurcationOptions options;
  options.speeds_km_h = std::move(speeds);
  options.disturbances_m = {5e-4, 0.006};
  options.duration_s = 8.0;
  options.settle_window_s = 2.0;
  options.threshold_m = 5e-4;
  options.method = method;
  options.time.sample_rate_Hz = 200.0;
  options.time.rtol = 1e-6;
  options.threads = 1;
  return options;
}

// The limit cycle's amplitude with the flange: the clearance plus the flange's deflection under the
// guiding force (< 2.5 mm, see above); at least 90 % of the clearance.
constexpr double kFlangeDeflectionBound_m = 2.5e-3;
constexpr double kClearanceFraction = 0.9;

TEST(Bifurcation, ContinuationKeepsTheFlangeLimitCycleAboveTheCriticalSpeedAndLosesItBelowTheFold) {
  const double critical = EigenCriticalSpeed_km_h();
  const ConicalFlange flange{true, 0.006, 40e6};
  const LinearTrainModel model = Bogie(critical / 3.6, flange);
  // Given rising: continuation visits them from the highest down.
  const std::vector<BifurcationPoint> points = BifurcationDiagram(
      model, FlangeBifurcation({critical - 40, critical - 20, critical + 20, critical + 40}, BifurcationMethod::kContinuation));
  // Per speed the run from rest with the small disturbance, then the branch's run while it lives: four
  // from rest, the branch at +40 and +20 on the cycle and lost at -20, nothing left to continue at -40.
  ASSERT_EQ(points.size(), 7u);
  const double expected_speed[] = {critical + 40, critical + 40, critical + 20, critical + 20, critical - 20, critical - 20, critical - 40};
  const int expected_step[] = {-1, 0, -1, 1, -1, 2, -1};
  for (std::size_t k = 0; k < points.size(); ++k) {
    ASSERT_TRUE(points[k].ok) << points[k].message;
    EXPECT_EQ(points[k].speed_km_h, expected_speed[k]) << k;
    EXPECT_EQ(points[k].continuation_step, expected_step[k]) << k;
  }
  for (int k : {1, 3}) {
    EXPECT_EQ(points[static_cast<std::size_t>(k)].branch, BifurcationBranch::kLimitCycle) << k;
    EXPECT_GT(points[static_cast<std::size_t>(k)].amplitude_m, kClearanceFraction * flange.clearance_m) << k;
    EXPECT_LT(points[static_cast<std::size_t>(k)].amplitude_m, flange.clearance_m + kFlangeDeflectionBound_m) << k;
  }
  // The first starts from the large offset; the continued one from the previous final state.
  EXPECT_EQ(points[1].disturbance_m, 0.006);
  EXPECT_LE(std::abs(points[3].disturbance_m), flange.clearance_m + kFlangeDeflectionBound_m);
  // Below the linear critical speed the cycle died: the branch folds between +20 and -20.
  EXPECT_EQ(points[5].branch, BifurcationBranch::kStationary);
  EXPECT_LT(points[5].amplitude_m, 1e-3);
  const std::optional<double> fold = ContinuationFoldSpeed_km_h(points);
  ASSERT_TRUE(fold);
  EXPECT_EQ(*fold, critical + 20);
  // The stationary solution: unstable above the linear critical speed (the small disturbance grows to
  // the cycle), stable below.
  EXPECT_EQ(points[0].branch, BifurcationBranch::kLimitCycle);
  EXPECT_EQ(points[2].branch, BifurcationBranch::kLimitCycle);
  EXPECT_EQ(points[4].branch, BifurcationBranch::kStationary);
  EXPECT_EQ(points[6].branch, BifurcationBranch::kStationary);
  // A flange-bounded cycle is kinematic: its wavelength V/f hardly changes with speed (3 %).
  ASSERT_GT(points[1].frequency_Hz, 0.0);
  ASSERT_GT(points[3].frequency_Hz, 0.0);
  const double wavelength_high = points[1].speed_km_h / 3.6 / points[1].frequency_Hz;
  const double wavelength_low = points[3].speed_km_h / 3.6 / points[3].frequency_Hz;
  EXPECT_NEAR(wavelength_low / wavelength_high, 1.0, 0.03);
}

TEST(Bifurcation, TheContinuationFoldAgreesWithTheRampDownsCriticalSpeed) {
  const double critical = EigenCriticalSpeed_km_h();
  const ConicalFlange flange{true, 0.006, 40e6};
  const LinearTrainModel model = Bogie(critical / 3.6, flange);
  constexpr double kStep_km_h = 5.0;
  std::vector<double> speeds;
  for (int k = 0; k <= 8; ++k) speeds.push_back(critical + 20 - kStep_km_h * k);
  const std::vector<BifurcationPoint> points = BifurcationDiagram(model, FlangeBifurcation(speeds, BifurcationMethod::kContinuation));
  const std::optional<double> fold = ContinuationFoldSpeed_km_h(points);
  ASSERT_TRUE(fold) << "the branch did not fold within the speeds";
  // The ramp-down from the same large offset, slow (0.5 km/h per s) so that its lag behind the fold is
  // small; the same threshold.
  RampDownOptions ramp = Ramp(critical + 20, critical - 40);
  ramp.deceleration_km_h_per_s = 0.5;
  ramp.initial_lateral_m = 0.006;
  ramp.threshold_m = 5e-4;
  ramp.time.rtol = 1e-6;
  ramp.time.wheelset_lateral_limit_m = 0.05;
  const RampDownResult r = RampDown(model, ramp);
  ASSERT_TRUE(r.ok) << r.message;
  ASSERT_TRUE(r.critical_speed_km_h);
  // The fold lies between the lowest speed on the cycle and the next one down: within one step.
  EXPECT_NEAR(*fold, *r.critical_speed_km_h, kStep_km_h);
  // Both at or below the linear critical speed (the flange keeps a cycle there; the tread's cone alone
  // would not).
  EXPECT_LE(*fold, critical + 1e-9);
  EXPECT_LT(*r.critical_speed_km_h, critical);
}

TEST(Bifurcation, TheFirstContinuationPointIsTheIndependentRunFromTheLargeOffsetBitForBit) {
  const double critical = EigenCriticalSpeed_km_h();
  const ConicalFlange flange{true, 0.006, 40e6};
  const LinearTrainModel model = Bogie(critical / 3.6, flange);
  const std::vector<BifurcationPoint> continued =
      BifurcationDiagram(model, FlangeBifurcation({critical + 20, critical + 40}, BifurcationMethod::kContinuation));
  const std::vector<BifurcationPoint> independent =
      BifurcationDiagram(model, FlangeBifurcation({critical + 40}, BifurcationMethod::kIndependent));
  ASSERT_EQ(continued.size(), 4u);
  ASSERT_EQ(independent.size(), 2u);
  // continued: [rest +40, branch +40, rest +20, branch +20]; independent: [small, large] at +40.
  for (std::size_t k = 0; k < 2; ++k) {
    ASSERT_TRUE(continued[k].ok && independent[k].ok);
    EXPECT_EQ(continued[k].disturbance_m, independent[k].disturbance_m);
    EXPECT_EQ(continued[k].amplitude_m, independent[k].amplitude_m);
    EXPECT_EQ(continued[k].frequency_Hz, independent[k].frequency_Hz);
    EXPECT_EQ(continued[k].wheelset, independent[k].wheelset);
    EXPECT_EQ(independent[k].continuation_step, -1);
  }
  EXPECT_EQ(continued[1].continuation_step, 0);
  EXPECT_EQ(continued[3].continuation_step, 1);
  // The continued run differs from a fresh one at that speed: it starts on the cycle.
  EXPECT_NE(continued[3].disturbance_m, 0.006);
}

TEST(En14363, LimitsAreTheStandardsFormulas) {
  // (Sigma Y)_rms,lim = (10 kN + P0/3)/2: a 170 kN axle gives (10 + 56.67)/2 = 33.33 kN.
  EXPECT_NEAR(SigmaYRmsLimit_N(170e3), 0.5 * (10e3 + 170e3 / 3.0), 1e-9);
  EXPECT_NEAR(SigmaYRmsLimit_N(170e3), 33333.333333, 1e-5);
  // (12 - m_b/5)/2 with m_b in t: a 2.5 t bogie gives 5.75 m/s^2.
  EXPECT_NEAR(BogieAccelerationRmsLimit_m_s2(2500), 5.75, 1e-12);
}

TEST(En14363, SlidingRmsBandPassAndDominantFrequencyOfSines) {
  const double rate = 200.0;
  std::vector<double> x;
  for (int i = 0; i < 4000; ++i) {
    const double t = i / rate;
    x.push_back(3.0 * std::sin(2 * M_PI * 1.5 * t) + 0.5 * std::sin(2 * M_PI * 12.0 * t));
  }
  // A window of whole periods of both sines: RMS^2 = 9/2 + 0.25/2.
  EXPECT_NEAR(MaxSlidingRms(x, 400), std::sqrt(4.5 + 0.125), 1e-9);
  // The band 1-3 Hz keeps the 1.5 Hz sine (20 s of record: both on DFT lines after padding to a fast size).
  const std::vector<double> band = BandPass(x, rate, 1.0, 3.0);
  ASSERT_EQ(band.size(), x.size());
  EXPECT_NEAR(MaxSlidingRms(std::vector<double>(band.begin() + 1000, band.begin() + 3000), 400), 3.0 / std::sqrt(2.0), 0.03);
  EXPECT_NEAR(DominantFrequency_Hz(x, rate, 0.5, 5.0), 1.5, 0.05);
  EXPECT_NEAR(DominantFrequency_Hz(x, rate, 5.0, 20.0), 12.0, 0.05);
}

}  // namespace
}  // namespace pneushield::vehicle
