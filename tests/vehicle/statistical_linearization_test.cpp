// Statistical linearisation of the train (vehicle/statistical_linearization.hpp): the bilinear damper's
// equivalent damping against Monte Carlo, the forced-amplitude machinery against the
// windshield_amplitude_m frequency domain, the low-rank path against the direct one, the iteration's
// fixed point, and the quasi-linear frequency domain against the time domain's mean.
#include <gtest/gtest.h>

#include <cmath>
#include <iostream>
#include <random>

#include "app/vehicle_job_analyses.hpp"
#include "pneushield/vehicle/ride_index.hpp"
#include "pneushield/vehicle/statistical_linearization.hpp"
#include "pneushield/vehicle/time_domain.hpp"
#include "pneushield/vehicle/track.hpp"
#include "pneushield/vehicle/train.hpp"

namespace pneushield::vehicle {
namespace {

TEST(StatisticalLinearization, BilinearEquivalentDampingMatchesMonteCarlo) {
  // E[F v]/E[v^2] over Gaussian samples; the ratio estimator's standard error by the delta method,
  // se = sqrt(var(F v - c v^2) / N) / E[v^2]; 5 standard errors.
  constexpr double kStandardErrors = 5.0;
  constexpr int kSamples = 400000;
  const double c1 = 2452.5e3, c2 = 49.95e3, v0 = 0.004;
  std::mt19937_64 rng(20240519);
  for (double sigma : {0.3 * v0, v0, 4.0 * v0}) {
    std::normal_distribution<double> normal(0.0, sigma);
    std::vector<double> fv(kSamples), vv(kSamples);
    double sum_fv = 0.0, sum_vv = 0.0;
    for (int i = 0; i < kSamples; ++i) {
      const double v = normal(rng), s = std::abs(v);
      const double f = std::copysign(s <= v0 ? c1 * s : c1 * v0 + c2 * (s - v0), v);
      fv[i] = f * v;
      vv[i] = v * v;
      sum_fv += fv[i];
      sum_vv += vv[i];
    }
    const double c_mc = sum_fv / sum_vv, mean_vv = sum_vv / kSamples;
    double var = 0.0;
    for (int i = 0; i < kSamples; ++i) var += std::pow(fv[i] - c_mc * vv[i], 2);
    const double se = std::sqrt(var / kSamples / kSamples) / mean_vv;
    const double c_eq = BilinearEquivalentDamping(c1, c2, v0, sigma);
    EXPECT_NEAR(c_eq, c_mc, kStandardErrors * se) << "sigma " << sigma << " se " << se;
  }
  EXPECT_EQ(BilinearEquivalentDamping(c1, c2, v0, 0.0), c1);
}

// A smooth track spectrum for the machinery checks (their equality does not depend on its shape).
double SmoothPsd(TrackComponent component, double f) {
  return (component == TrackComponent::kCrossLevel ? 1e-8 : 1e-6) / (0.04 + f * f);
}

TEST(StatisticalLinearization, ForcedAmplitudeEqualsTheWindshieldAmplitudePath) {
  // Every subunit forced to X = 1 mm (a node of the amplitude grid): the same describing function on the
  // same direct path as analysis.frequency_domain.windshield_amplitude_m, so the same ride to round-off.
  constexpr double kSamePath = 1e-12;
  // The low-rank modal path against the direct one: the modal decomposition's round-off (as the modal
  // path against the direct one in describing_function_test), 1e-7 relative.
  constexpr double kLowRank = 1e-7;
  TrainParams p;
  p.intercar.element = IntercarElement::kWindshield;
  const LinearTrainModel model = BuildTrain(p, 300.0 / 3.6);
  const TrackSection track = ParseTrackSection(p.track, "vehicle.track");
  const double f_min = 0.1, f_max = 20.0, df = 0.05;
  const auto reference = vehicle_job::FrequencyDomain(p, model, track, f_min, f_max, df, 1e-3);
  StatisticalOptions o;
  o.f_min_Hz = f_min;
  o.f_max_Hz = f_max;
  o.df_Hz = df;
  o.fixed_windshield_amplitude_m = 1e-3;
  o.method = ResponseMethod::kDirect;
  const StatisticalResult r =
      StatisticalLinearization(p, model, vehicle_job::TrackInputPsd(track, model.speed_m_s), o);
  ASSERT_TRUE(r.converged) << r.message;
  ASSERT_EQ(r.subunits.size(), 24u);
  for (const auto& u : r.subunits) EXPECT_EQ(u.amplitude_m, 1e-3);
  const auto forced = vehicle_job::FrequencyDomainOf(r.frequency_model, track, f_min, f_max, df, ResponseMethod::kDirect);
  const auto low_rank =
      vehicle_job::FrequencyDomainOf(r.frequency_model, track, f_min, f_max, df, ResponseMethod::kModalLowRank);
  ASSERT_EQ(forced.rms.size(), reference.rms.size());
  for (const auto& [name, value] : reference.rms) {
    EXPECT_NEAR(forced.rms.at(name), value, kSamePath * value) << name;
    EXPECT_NEAR(low_rank.rms.at(name), value, kLowRank * value) << name;
  }
  for (const auto& [name, value] : reference.sperling) {
    EXPECT_NEAR(forced.sperling.at(name), value, kSamePath * value) << name;
    EXPECT_NEAR(low_rank.sperling.at(name), value, kLowRank * value) << name;
  }
  // Transfer functions, every output and input, at a few frequencies.
  std::vector<int> outputs;
  for (int i = 0; i < static_cast<int>(model.outputs.size()); ++i) outputs.push_back(i);
  const FrequencyResponse direct(r.frequency_model, outputs, ResponseMethod::kDirect);
  const FrequencyResponse modal(r.frequency_model, outputs, ResponseMethod::kModalLowRank);
  for (double f : {0.3, 1.1, 4.0, 17.0}) {
    const Eigen::MatrixXcd a = direct.Transfer(f), b = modal.Transfer(f);
    EXPECT_LT((a - b).norm(), kLowRank * a.norm()) << f << " Hz";
  }
}

// The check case: the sizing-example windshield (twelve subunits per joint), bilinear (or linear) yaw
// dampers, conicity 0.05, German high track, 300 km/h.
TrainParams CheckCase(DamperLaw yaw_damper = DamperLaw::kBilinear) {
  TrainParams p;
  p.intercar.element = IntercarElement::kWindshield;
  p.intercar.windshield.subunit = SubunitParams{};
  p.secondary.yaw_damper.law = yaw_damper;
  p.contact.conicity = 0.05;
  p.track = {{"spectrum", "german_high"}};
  return p;
}

TEST(StatisticalLinearization, ConvergesToAFixedPoint) {
  const TrainParams p = CheckCase();
  const LinearTrainModel model = BuildTrain(p, 300.0 / 3.6);
  const TrackSection track = ParseTrackSection(p.track, "vehicle.track");
  const InputPsd psd = vehicle_job::TrackInputPsd(track, model.speed_m_s);
  StatisticalOptions o;
  DescribingFunctionCache cache(p.intercar.windshield.subunit, p.intercar.windshield.ambient,
                                DescribingFunctionOptions{});
  const StatisticalResult r = StatisticalLinearization(p, model, psd, o, &cache);
  ASSERT_TRUE(r.converged) << r.message;
  EXPECT_LT(r.iterations, o.max_iterations);
  EXPECT_EQ(r.subunits.size(), 24u);
  EXPECT_EQ(r.dampers.size(), 12u);
  // Re-linearised at the converged sigmas, the response moves no sigma by more than the tolerance.
  const StatisticalResult again = StatisticalStep(p, model, psd, o, r, &cache);
  EXPECT_LT(again.max_relative_change, kSigmaTolerance);
  for (std::size_t i = 0; i < r.dampers.size(); ++i) {
    EXPECT_LT(r.dampers[i].equivalent_damping_Ns_per_m, p.secondary.yaw_damper.c_N_s_per_m);
    EXPECT_GT(r.dampers[i].equivalent_damping_Ns_per_m, p.secondary.yaw_damper.post_blow_off_c_N_s_per_m);
  }
  std::cout << "iterations " << r.iterations << ", describing functions computed " << cache.NodesComputed() << "\n";
  for (const auto& u : r.subunits) std::cout << u.port << " X = " << u.amplitude_m << " m\n";
  for (const auto& d : r.dampers)
    std::cout << d.port << " sigma_v = " << d.velocity_sigma_m_per_s << " m/s, c_eq = " << d.equivalent_damping_Ns_per_m << "\n";
}

// W of every car's floor centre (lateral, vertical) and RMS of a_x, a_y, a_z: the frequency domain at the
// converged statistical linearisation against the mean of 5 seeds x 60 s of the time domain, within the
// issue's 0.05 in W and 10 % in RMS.
void ExpectQuasiLinearAgreesWithTheTimeDomain(const TrainParams& p, double speed_km_h) {
  constexpr double kSperling = 0.05;
  constexpr double kRms = 0.10;
  constexpr int kSeeds = 5;
  const LinearTrainModel model = BuildTrain(p, speed_km_h / 3.6);
  const TrackSection base = ParseTrackSection(p.track, "vehicle.track");
  const double f_min = 0.1, f_max = 40.0, df = 0.0025;
  const vehicle_job::FrequencyDomainResult small_signal =
      vehicle_job::FrequencyDomain(p, model, base, f_min, f_max, df, std::nullopt);
  const StatisticalResult r = vehicle_job::Statistical(p, model, base, f_min, f_max, df);
  ASSERT_TRUE(r.converged) << r.message;
  const vehicle_job::FrequencyDomainResult statistical =
      vehicle_job::FrequencyDomainOf(r.frequency_model, base, f_min, f_max, df, ResponseMethod::kModalLowRank);

  struct Channel {
    int index;
    RideDirection direction;
  };
  std::vector<Channel> channels;
  for (int i = 0; i < static_cast<int>(model.outputs.size()); ++i) {
    const OutputRole& role = model.outputs[i].role;
    if (role.position != OutputPosition::kFloorCentre || role.quantity != OutputQuantity::kAcceleration) continue;
    channels.push_back({i, role.direction == Axis::kY   ? RideDirection::kLateral
                           : role.direction == Axis::kZ ? RideDirection::kVertical
                                                        : RideDirection::kLongitudinal});
  }
  ASSERT_EQ(channels.size(), 9u);
  std::vector<double> w_sum(channels.size(), 0.0), ms_sum(channels.size(), 0.0);
  const double speed = model.speed_m_s;
  double x_min = 0.0, x_max = 0.0;
  for (const auto& in : model.inputs) {
    x_min = std::min(x_min, in.x_m);
    x_max = std::max(x_max, in.x_m);
  }
  TimeDomainOptions options;
  options.duration_s = 60.0;
  options.warmup_s = 5.0;
  options.sample_rate_Hz = 200.0;
  options.rtol = 1e-5;
  for (int seed = 1; seed <= kSeeds; ++seed) {
    TrackSection track = base;
    track.seed = static_cast<std::uint64_t>(seed);
    const TrackProfile profile(MakeSpectrum(track), track.components,
                               speed * (options.warmup_s + options.duration_s) + (x_max - x_min) + 10.0,
                               2.0 * M_PI * f_min / speed, 2.0 * M_PI * f_max / speed, track.seed);
    const TimeDomainResult td = SimulateTimeDomain(model, ProfileInputs(model, profile), options);
    ASSERT_TRUE(td.ok) << td.message;
    for (std::size_t c = 0; c < channels.size(); ++c) {
      const std::vector<double>& x = td.channels[channels[c].index];
      double mean = 0.0, ms = 0.0;
      for (double v : x) mean += v / x.size();
      for (double v : x) ms += (v - mean) * (v - mean) / x.size();
      ms_sum[c] += ms;
      if (channels[c].direction == RideDirection::kLongitudinal) continue;
      const auto windows = WindowedRide(x, options.sample_rate_Hz, channels[c].direction, 5.0);
      double w = 0.0;
      for (const auto& win : windows) w += win.sperling / windows.size();
      w_sum[c] += w;
    }
  }
  for (std::size_t c = 0; c < channels.size(); ++c) {
    const std::string& name = model.outputs[channels[c].index].name;
    const double rms_td = std::sqrt(ms_sum[c] / kSeeds);
    const double rms_sl = statistical.rms.at(name), rms_ss = small_signal.rms.at(name);
    std::cout << name << ": RMS td " << rms_td << " statistical " << rms_sl << " (" << (rms_sl / rms_td - 1.0) * 100
              << " %) small-signal " << rms_ss << " (" << (rms_ss / rms_td - 1.0) * 100 << " %)";
    EXPECT_NEAR(rms_sl, rms_td, kRms * rms_td) << name;
    if (channels[c].direction != RideDirection::kLongitudinal) {
      const double w_td = w_sum[c] / kSeeds;
      const double w_sl = statistical.sperling.at(name), w_ss = small_signal.sperling.at(name);
      std::cout << "; W td " << w_td << " statistical " << w_sl << " (" << w_sl - w_td << ") small-signal " << w_ss
                << " (" << w_ss - w_td << ")";
      EXPECT_NEAR(w_sl, w_td, kSperling) << name;
    }
    std::cout << "\n";
  }
}

TEST(StatisticalLinearization, QuasiLinearFrequencyDomainAgreesWithTheTimeDomain) {
  // Linear yaw dampers at 300 km/h: with bilinear ones the time domain of this case hunts (seed 1: M2.ws1
  // leaves 0.05 m at 50 s, docs/guide/vehicle.md "Statistical linearisation"), so there is no stationary
  // response to compare; the windshield's amplitude dependence is what this case checks.
  ExpectQuasiLinearAgreesWithTheTimeDomain(CheckCase(DamperLaw::kLinear), 300.0);
}

TEST(StatisticalLinearization, QuasiLinearFrequencyDomainAgreesWithTheTimeDomainWithBilinearYawDampers) {
  // The bilinear yaw dampers' equivalent damping at their velocity sigma together with the windshield's
  // describing functions, at 250 km/h, where none of the 5 seeds' time domains runs away (at 300 km/h, 3 of
  // 10 runs with the linear or the Polach creep law do: docs/guide/vehicle.md "Statistical linearisation").
  ExpectQuasiLinearAgreesWithTheTimeDomain(CheckCase(DamperLaw::kBilinear), 250.0);
}

}  // namespace
}  // namespace pneushield::vehicle
