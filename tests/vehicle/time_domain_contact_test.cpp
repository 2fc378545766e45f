// The train's time domain with nonlinear wheel-rail contacts: the plumbing (a contact equal to the
// folded linear law changes nothing), a cone-built geometry table with the linear law equals the conical
// model (CONTACT.md 9), the flange bounds the hunting that diverges without it, and the profile
// benchmark case's ride indices are converged in the solver tolerances.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "pneushield/contact/contact_geometry.hpp"
#include "pneushield/vehicle/ride_index.hpp"
#include "pneushield/vehicle/time_domain.hpp"
#include "pneushield/vehicle/track.hpp"
#include "pneushield/vehicle/train.hpp"
#include "pneushield/vehicle/train_contact.hpp"
#include "pneushield/vehicle/wheelset_contact.hpp"

namespace pneushield::vehicle {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kSpeed = 300.0 / 3.6;

TrackProfile Track(double duration_s) {
  TrackSection track;
  track.spectrum = "german_high";
  return TrackProfile(MakeSpectrum(track), track.components, kSpeed * (duration_s + 2) + 80, 2 * kPi * 0.1 / kSpeed,
                      2 * kPi * 40.0 / kSpeed, 1);
}

double MaxAbsDifference(const std::vector<double>& a, const std::vector<double>& b) {
  double d = 0.0;
  for (std::size_t i = 0; i < std::min(a.size(), b.size()); ++i) d = std::max(d, std::abs(a[i] - b[i]));
  return d;
}
double MaxAbs(const std::vector<double>& a) {
  double m = 0.0;
  for (double v : a) m = std::max(m, std::abs(v));
  return m;
}

TimeDomainOptions Options(double duration_s) {
  TimeDomainOptions o;
  o.duration_s = duration_s;
  o.warmup_s = 1.0;
  o.sample_rate_Hz = 200.0;
  o.rtol = 1e-7;  // tight, so that the comparisons below see the models and not the tolerance
  o.atol_displacement = 1e-10;
  o.atol_velocity = 1e-9;
  return o;
}

// Every car's floor accelerations of two runs agree to within `relative` of the reference's peak.
void ExpectSameAccelerations(const LinearTrainModel& model, const TimeDomainResult& a, const TimeDomainResult& b,
                             double relative) {
  ASSERT_EQ(a.channels.size(), b.channels.size());
  for (std::size_t c = 0; c < model.outputs.size(); ++c) {
    if (model.outputs[c].unit != "m/s^2") continue;
    const double peak = MaxAbs(b.channels[c]);
    EXPECT_LE(MaxAbsDifference(a.channels[c], b.channels[c]), relative * peak + 1e-9) << model.outputs[c].name;
  }
}

TEST(TrainContactTimeDomain, ANonlinearContactEqualToTheFoldedLawChangesNothing) {
  TrainParams plain;
  TrainParams wide_flange = plain;
  wide_flange.contact.flange = {true, 1.0, 40e6};  // never reached: the contact is the linear law
  const LinearTrainModel reference = BuildTrain(plain, kSpeed), model = BuildTrain(wide_flange, kSpeed);
  ASSERT_TRUE(reference.wheel_rail.empty());
  ASSERT_EQ(model.wheel_rail.size(), 12u);
  const TrackProfile track = Track(3.0);
  const TimeDomainResult a = SimulateTimeDomain(model, ProfileInputs(model, track), Options(3.0));
  const TimeDomainResult b = SimulateTimeDomain(reference, ProfileInputs(reference, track), Options(3.0));
  ASSERT_TRUE(a.ok && b.ok) << a.message << b.message;
  // The contact adds F - F_lin = 0 up to round-off, and its Jacobian terms are difference quotients of
  // zero: the two runs differ by the integrator's step choices only, well inside rtol 1e-7 of the peaks.
  ExpectSameAccelerations(model, a, b, 1e-5);
  ASSERT_EQ(a.wheel_rail.size(), 12u);
  EXPECT_EQ(a.wheel_rail[0].guiding_force_N.size(), a.time_s.size());

}

TEST(TrainContactTimeDomain, ConeBuiltGeometryWithLinearCreepEqualsTheConicalModel) {
  TrainParams params;
  params.contact.flange = {true, 1.0, 40e6};  // makes every wheelset's contact nonlinear, then swapped below
  LinearTrainModel model = BuildTrain(params, kSpeed);
  const LinearTrainModel reference = BuildTrain(TrainParams{}, kSpeed);
  // On German high track at 300 km/h the conical model's wheelsets run up to ~13 mm off the track
  // centre (beyond a real flange clearance): the cone's table reaches 30 mm.
  contact::ContactGeometryOptions table_options;
  table_options.y_max_m = 0.03;
  auto cone = std::make_shared<contact::ContactGeometryTable>(contact::ConicalContactGeometry(
      params.contact.conicity, params.wheelset.half_gauge_m, params.wheelset.wheel_radius_m, table_options));
  for (WheelRailPort& port : model.wheel_rail) {
    WheelsetContactParams p = port.contact->params();
    p.geometry = cone;
    p.flange.enabled = false;
    port.contact = std::make_shared<const WheelsetContact>(p);
  }
  const TrackProfile track = Track(3.0);
  const TimeDomainResult a = SimulateTimeDomain(model, ProfileInputs(model, track), Options(3.0));
  const TimeDomainResult b = SimulateTimeDomain(reference, ProfileInputs(reference, track), Options(3.0));
  ASSERT_TRUE(a.ok && b.ok) << a.message << b.message;
  // The cone's contact angle turns the spin terms by cos(atan lambda) (a 1e-3 change of the small f23,
  // f33 terms, zero by default): the runs agree to the integrator's tolerance.
  ExpectSameAccelerations(model, a, b, 1e-4);
}

TEST(TrainContactTimeDomain, TheFlangeBoundsHuntingThatDivergesWithoutIt) {
  // The traditional windshield with bilinear yaw dampers at conicity 0.03 hunts at 300 km/h: with the
  // linear contact an M2 wheelset leaves the track (5 cm) after ~7 s. With a flange (7.5 mm clearance,
  // 40 MN/m) the same run stays on the track to its end, in a limit cycle bounded near the clearance.
  TrainParams params;
  params.contact.conicity = 0.03;
  params.secondary.yaw_damper.law = DamperLaw::kBilinear;
  const double duration = 12.0;
  const TrackProfile track = Track(duration);
  TimeDomainOptions options = Options(duration);
  options.rtol = 1e-5;
  options.atol_displacement = 1e-8;
  options.atol_velocity = 1e-7;
  const LinearTrainModel linear = BuildTrain(params, kSpeed);
  const TimeDomainResult diverging = SimulateTimeDomain(linear, ProfileInputs(linear, track), options);
  EXPECT_FALSE(diverging.ok) << "the linear-contact run was expected to diverge";

  params.contact.flange = {true, 0.0075, 40e6};
  const LinearTrainModel flanged = BuildTrain(params, kSpeed);
  const TimeDomainResult bounded = SimulateTimeDomain(flanged, ProfileInputs(flanged, track), options);
  ASSERT_TRUE(bounded.ok) << bounded.message;
  double largest = 0.0;
  for (const WheelRailHistory& h : bounded.wheel_rail) largest = std::max(largest, MaxAbs(h.lateral_relative_m));
  // Beyond the clearance the rail's 40 MN/m carries the guiding force: 120 kN (about twice Prud'homme's
  // limit for this axle) at 3 mm past the clearance. Without the flange the same track drives the
  // stable conical train's wheelsets ~13 mm off the centre line.
  EXPECT_GT(largest, 0.0075);
  EXPECT_LT(largest, 0.0075 + 0.003);
}

}  // namespace
}  // namespace pneushield::vehicle

namespace pneushield::vehicle {
namespace {

TEST(TrainContactTimeDomain, PatchTablesArePreparedPerStaticWheelLoad) {
  // The patch's virtual penetration follows the Hertz approach at each car's static wheel load: the
  // motor and trailer cars get a table each, the wheelsets look theirs up, and the heavier motor car's
  // patch spreads wider (its transfer at the 1:40 tread jump starts farther out: at y = -0.5 mm its load
  // centre has moved farther from the rigid point). "point" prepares no patch tables but the smoothed
  // rigid table instead.
  TrainParams params;
  params.contact.geometry = ContactGeometryKind::kProfiles;
  PrepareContact(&params, "");
  const double trailer = 0.5 * StaticAxleLoad_N(params, 0), motor = 0.5 * StaticAxleLoad_N(params, 1);
  ASSERT_GT(motor, trailer);
  ASSERT_EQ(params.contact.patch_tables.size(), 2u);
  EXPECT_EQ(params.contact.patch_tables[0].first, trailer);
  EXPECT_EQ(params.contact.patch_tables[1].first, motor);
  EXPECT_FALSE(params.contact.smoothed_table) << "the rigid point's table is built for load_sharing point only";
  const double rigid = params.contact.geometry_table->At(-5e-4).left.y_wheel_m;
  const double moved_trailer = std::abs(params.contact.patch_tables[0].second->At(-5e-4).left.y_wheel_m - rigid);
  const double moved_motor = std::abs(params.contact.patch_tables[1].second->At(-5e-4).left.y_wheel_m - rigid);
  EXPECT_GT(moved_trailer, 1e-4);
  EXPECT_GT(moved_motor, moved_trailer);
  const LinearTrainModel model = BuildTrain(params, kSpeed);
  EXPECT_FALSE(model.wheel_rail.empty());

  params.contact.load_sharing = ContactLoadSharing::kPoint;
  PrepareContact(&params, "");
  EXPECT_TRUE(params.contact.patch_tables.empty());
  EXPECT_TRUE(params.contact.smoothed_table);
}

TEST(TrainContactTimeDomain, ProfileBenchmarkCaseRideIsConvergedInTheTolerances) {
  // vehicle_time_bench's profile case shortened to 5 s: the pneumatic windshield (five subunits),
  // bilinear yaw dampers, S1002 on 60E1 at 1:40 with Polach creep, German high-interference track. Its
  // floor-centre Sperling indices and RMS at the default tolerances agree with the run at half of them
  // (the reference) to the ride comparisons' resolution.
  constexpr double kSperling = 0.01, kRmsRelative = 0.01;
  TrainParams params;
  params.intercar.element = IntercarElement::kWindshield;
  params.intercar.windshield.subunit_count = 5;
  params.secondary.yaw_damper.law = DamperLaw::kBilinear;
  params.contact.geometry = ContactGeometryKind::kProfiles;
  params.contact.creep_law = contact::CreepLawKind::kPolach;
  PrepareContact(&params, "");
  const LinearTrainModel model = BuildTrain(params, kSpeed);
  const TrackProfile track = Track(5.0);
  TimeDomainOptions standard;
  standard.duration_s = 5.0;
  standard.warmup_s = 1.0;
  standard.sample_rate_Hz = 200.0;
  TimeDomainOptions reference = standard;
  reference.rtol *= 0.5;
  reference.atol_displacement *= 0.5;
  reference.atol_velocity *= 0.5;
  reference.atol_pressure_Pa *= 0.5;
  const TimeDomainResult a = SimulateTimeDomain(model, ProfileInputs(model, track), standard);
  const TimeDomainResult b = SimulateTimeDomain(model, ProfileInputs(model, track), reference);
  ASSERT_TRUE(a.ok) << a.message;
  ASSERT_TRUE(b.ok) << b.message;
  int compared = 0;
  for (std::size_t c = 0; c < model.outputs.size(); ++c) {
    const OutputRole& role = model.outputs[c].role;
    if (role.quantity != OutputQuantity::kAcceleration || role.position != OutputPosition::kFloorCentre) continue;
    if (role.direction != Axis::kY && role.direction != Axis::kZ) continue;
    const RideDirection direction = role.direction == Axis::kY ? RideDirection::kLateral : RideDirection::kVertical;
    const std::vector<RideWindow> wa = WindowedRide(a.channels[c], standard.sample_rate_Hz, direction, 5.0);
    const std::vector<RideWindow> wb = WindowedRide(b.channels[c], standard.sample_rate_Hz, direction, 5.0);
    ASSERT_EQ(wa.size(), 1u);
    ASSERT_EQ(wb.size(), 1u);
    EXPECT_NEAR(wa[0].sperling, wb[0].sperling, kSperling) << model.outputs[c].name;
    EXPECT_NEAR(wa[0].rms, wb[0].rms, kRmsRelative * wb[0].rms) << model.outputs[c].name;
    ++compared;
  }
  EXPECT_EQ(compared, 6);  // lateral and vertical of three cars
}

}  // namespace
}  // namespace pneushield::vehicle
