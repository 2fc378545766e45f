// The car-body oscillation measures of a run with nonlinear contacts (oscillation.csv, comparison.csv):
// on synthetic records of known sinusoids the frequency, the amplitudes and the excursion come out in
// closed form, and what lies outside the car-body-hunting band does not count.
#include <gtest/gtest.h>

#include <cmath>

#include "app/vehicle_job_time_domain.hpp"
#include "pneushield/vehicle/train.hpp"

namespace pneushield::vehicle_job {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kSampleRate_Hz = 200.0;
constexpr double kDuration_s = 20.0;  // 32 cycles of 1.6 Hz: the line falls on a periodogram bin
// Ideal band-pass on whole cycles and a window of whole cycles: exact up to rounding and the filter's
// leakage of the sinusoids outside the band (none: they too are on bins).
constexpr double kRelativeTolerance = 1e-6;

struct Record {
  vehicle::LinearTrainModel model;
  vehicle::TimeDomainResult run;
};

Record SyntheticRun(double carbody_f_Hz, double acc_amplitude, double wheelset_amplitude_m) {
  vehicle::TrainParams train;
  train.contact.flange = {true, 1.0, 40e6};  // a nonlinear contact per wheelset (never reached here)
  Record r{vehicle::BuildTrain(train, 300.0 / 3.6), {}};
  const std::size_t n = static_cast<std::size_t>(kDuration_s * kSampleRate_Hz);
  for (std::size_t i = 0; i < n; ++i) r.run.time_s.push_back(static_cast<double>(i) / kSampleRate_Hz);
  r.run.channels.assign(r.model.outputs.size(), std::vector<double>(n, 0.0));
  vehicle::OutputRole floor;
  floor.car = 1;
  floor.quantity = vehicle::OutputQuantity::kAcceleration;
  floor.direction = vehicle::Axis::kY;
  floor.position = vehicle::OutputPosition::kFloorCentre;
  const int channel = r.model.FindOutput(floor);
  EXPECT_GE(channel, 0);
  for (std::size_t i = 0; i < n; ++i) {
    const double t = r.run.time_s[i];
    // The sway at 0.6 Hz and a bogie line at 5 Hz, larger than the hunting, lie outside the band.
    r.run.channels[static_cast<std::size_t>(channel)][i] = acc_amplitude * std::sin(2 * kPi * carbody_f_Hz * t) +
                                                           2.0 * acc_amplitude * std::sin(2 * kPi * 0.6 * t) +
                                                           3.0 * acc_amplitude * std::sin(2 * kPi * 5.0 * t);
  }
  for (const vehicle::WheelRailPort& port : r.model.wheel_rail) {
    vehicle::WheelRailHistory h;
    h.name = port.name;
    h.lateral_relative_m.assign(n, 0.0);
    h.guiding_force_N.assign(n, 0.0);
    const auto& role = r.model.bodies[static_cast<std::size_t>(port.body)].role;
    if (role.car == 1)
      for (std::size_t i = 0; i < n; ++i)
        h.lateral_relative_m[i] = wheelset_amplitude_m * role.index * std::cos(2 * kPi * carbody_f_Hz * r.run.time_s[i]);
    r.run.wheel_rail.push_back(h);
  }
  return r;
}

TEST(CarbodyOscillation, KnownSinusoidsGiveTheirFrequencyAndAmplitudes) {
  constexpr double kF_Hz = 1.6, kAcc = 0.12, kWheelset_m = 1e-3;
  const Record r = SyntheticRun(kF_Hz, kAcc, kWheelset_m);
  std::vector<En14363Row> en14363(2);
  en14363[0] = {"M2", "M2.ws1", 20e3, 28e3, 0, 0, 0};
  en14363[1] = {"M2", "M2.ws3", 25e3, 28e3, 0, 0, 0};
  const std::vector<CarOscillation> cars = CarOscillations(r.model, r.run, en14363, kSampleRate_Hz);
  ASSERT_EQ(cars.size(), r.model.car_labels.size());
  const CarOscillation& m2 = cars[1];
  EXPECT_DOUBLE_EQ(m2.f_Hz, kF_Hz);
  EXPECT_NEAR(m2.acc_amplitude_m_s2, kAcc, kRelativeTolerance * kAcc);
  const double omega = 2 * kPi * kF_Hz;
  EXPECT_NEAR(m2.displacement_amplitude_m, kAcc / (omega * omega), kRelativeTolerance * kAcc / (omega * omega));
  // The car's wheelsets 1-4 carry 1, 2, 3, 4 mm: the largest counts, as amplitude and as excursion.
  EXPECT_NEAR(m2.wheelset_amplitude_m, 4 * kWheelset_m, kRelativeTolerance * 4 * kWheelset_m);
  EXPECT_DOUBLE_EQ(m2.wheelset_max_m, 4 * kWheelset_m);
  EXPECT_DOUBLE_EQ(m2.sigma_y_rms_max_N, 25e3);
  EXPECT_DOUBLE_EQ(m2.sigma_y_limit_N, 28e3);
  // A car at rest: no amplitude, no excursion, and no Sigma Y row.
  const CarOscillation& t1 = cars[0];
  EXPECT_NEAR(t1.acc_amplitude_m_s2, 0.0, 1e-15);
  EXPECT_DOUBLE_EQ(t1.wheelset_max_m, 0.0);
  EXPECT_TRUE(std::isnan(t1.sigma_y_rms_max_N));
}

TEST(CarbodyOscillation, ARunWithoutNonlinearContactsHasNone) {
  const vehicle::LinearTrainModel model = vehicle::BuildTrain(vehicle::TrainParams{}, 300.0 / 3.6);
  ASSERT_TRUE(model.wheel_rail.empty());
  vehicle::TimeDomainResult run;
  run.time_s = {0.0, 0.005};
  run.channels.assign(model.outputs.size(), std::vector<double>(2, 0.0));
  EXPECT_TRUE(CarOscillations(model, run, {}, kSampleRate_Hz).empty());
}

}  // namespace
}  // namespace pneushield::vehicle_job
