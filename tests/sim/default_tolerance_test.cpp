// Accuracy study that picks the default solver settings (SolverOptions{}: explicit Dormand-Prince
// integrator, rtol 1e-7, pss_tolerance 3e-6, 256 samples per period, the frequency-slope predictor of
// a sweep). Oracle: runs of the other integrator (CVODES BDF) converged far tighter (rtol 1e-12, atol
// 1e-9 Pa, pss_tolerance 1e-13, 4096 samples). Over the benchmark grid (sizing-example subunit, 20
// log-spaced frequencies 0.25-10 Hz x 0.5/1/2/3 mm, a warm-started sweep as characterize runs it)
// and over the default experiment (its four devices, 30 frequencies at 1 mm) every metric of the
// defaults lies within 1e-5 (relative) of the tight run. Measured (2026-12): worst 1.9e-6 on the grid
// and 2.3e-6 on the default experiment, 1.1 periods per loop; at rtol 1e-8, 1.4e-6 and 9.7e-7 for 25 %
// more work, at rtol 3e-7 2.8e-5 on the grid. (BDF, the earlier defaults at rtol 1e-8: 2.6e-6 and 9e-7,
// 1.6 periods per loop; BDF at rtol 1e-7 reached 1.0e-5, and pss_tolerance 3e-5 1.5e-5, the
// first-order corrected loop.) What allows 256 samples is the exact
// loop energy of a simulated sinusoid, E = pi*X*a1: the closed trapezoid of F dx it replaces is biased by
// (2 pi/M)^2/6 = 1e-4 at M = 256, checked below against that closed form. The earlier solver (BDF,
// rtol 1e-9, pss_tolerance 1e-9, 2048 samples) stays available as settings and is tighter still
// (3.2e-7).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "pneushield/config/experiment.hpp"
#include "pneushield/sim/characterize.hpp"

namespace pneushield {
namespace {

// The accuracy the defaults promise (README, solver).
constexpr double kStatedAccuracy = 1e-5;
// The earlier defaults: measured worst 1.4e-7 on the grid; the bound leaves room for platform rounding.
constexpr double kEarlierSettingsAccuracy = 2e-6;

std::vector<double> GridFrequencies() {
  std::vector<double> f;
  for (int i = 0; i < 20; ++i) f.push_back(0.25 * std::pow(40.0, i / 19.0));
  return f;
}
const std::vector<double> kGridAmplitudes = {0.5e-3, 1e-3, 2e-3, 3e-3};

SolverOptions TightSettings() {
  SolverOptions o;
  o.rtol = 1e-12;
  o.atol_Pa = 1e-9;
  o.pss_tolerance = 1e-13;
  o.samples_per_period = 4096;
  o.integrator = LoopIntegratorKind::kBdf;  // an independent integrator as the oracle
  return o;
}

SolverOptions EarlierSettings() {
  SolverOptions o;
  o.rtol = 1e-9;
  o.pss_tolerance = 1e-9;
  o.samples_per_period = 2048;
  o.integrator = LoopIntegratorKind::kBdf;
  return o;
}

CharacterizationResult Sweep(const Device& device, const std::vector<double>& f, const std::vector<double>& x,
                             const SolverOptions& solver) {
  CharacterizationOptions options;
  options.solver = solver;
  options.threads = 2;
  return Characterize(device, f, x, options);
}

// Largest relative difference of any reported metric; every one beyond `bound` is a failure.
double WorstRelativeDifference(const CharacterizationResult& run, const CharacterizationResult& reference,
                               double bound, const std::string& label) {
  EXPECT_EQ(run.failures, 0) << label;
  EXPECT_EQ(reference.failures, 0) << label;
  EXPECT_EQ(run.conditions.size(), reference.conditions.size()) << label;
  double worst = 0.0;
  for (std::size_t i = 0; i < std::min(run.conditions.size(), reference.conditions.size()); ++i) {
    const LoopResponse& a = run.conditions[i].response;
    const LoopResponse& b = reference.conditions[i].response;
    const std::string where = label + ", " + std::to_string(run.conditions[i].frequency_Hz) + " Hz, " +
                              std::to_string(run.conditions[i].amplitude) + " m: ";
    const std::pair<const char*, std::pair<double, double>> metrics[] = {
        {"k_storage", {a.metrics.k_storage, b.metrics.k_storage}},
        {"k_loss", {a.metrics.k_loss, b.metrics.k_loss}},
        {"loss_factor", {a.metrics.loss_factor, b.metrics.loss_factor}},
        {"c_eq", {a.metrics.c_eq, b.metrics.c_eq}},
        {"energy_per_cycle", {a.metrics.energy_per_cycle, b.metrics.energy_per_cycle}},
        {"k_extremes", {a.metrics.k_extremes, b.metrics.k_extremes}},
        {"min_pressure_ratio", {a.min_pressure_ratio, b.min_pressure_ratio}},
        {"max_pressure_swing_Pa", {a.max_pressure_swing_Pa, b.max_pressure_swing_Pa}}};
    for (const auto& [name, values] : metrics) {
      if (values.second == 0.0 && values.first == 0.0) continue;  // the damper has no pressures
      const double relative = std::abs(values.first - values.second) / std::abs(values.second);
      worst = std::max(worst, relative);
      EXPECT_LE(relative, bound) << where << name << " " << values.first << " vs " << values.second;
    }
  }
  return worst;
}

std::string Scientific(double value) {
  char text[32];
  std::snprintf(text, sizeof text, "%.2e", value);
  return text;
}

class DefaultSolverSettings : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    const Device device(WindshieldParams{}, ExcitationMode::kLongitudinal);
    grid_reference_ = new CharacterizationResult(Sweep(device, GridFrequencies(), kGridAmplitudes, TightSettings()));
  }
  static void TearDownTestSuite() {
    delete grid_reference_;
    grid_reference_ = nullptr;
  }
  static CharacterizationResult* grid_reference_;
};
CharacterizationResult* DefaultSolverSettings::grid_reference_ = nullptr;

TEST_F(DefaultSolverSettings, EveryGridMetricWithinTheStatedAccuracyOfATightRun) {
  const Device device(WindshieldParams{}, ExcitationMode::kLongitudinal);
  const CharacterizationResult standard = Sweep(device, GridFrequencies(), kGridAmplitudes, SolverOptions{});
  const double worst = WorstRelativeDifference(standard, *grid_reference_, kStatedAccuracy, "grid");
  RecordProperty("worst_relative_difference", Scientific(worst));
  RecordProperty("periods_per_loop", std::to_string(standard.mean_periods_per_loop()));
}

TEST_F(DefaultSolverSettings, EarlierSettingsRemainAvailableAndTighter) {
  const Device device(WindshieldParams{}, ExcitationMode::kLongitudinal);
  const CharacterizationResult earlier = Sweep(device, GridFrequencies(), kGridAmplitudes, EarlierSettings());
  const double worst = WorstRelativeDifference(earlier, *grid_reference_, kEarlierSettingsAccuracy, "earlier");
  RecordProperty("worst_relative_difference", Scientific(worst));
}

// Why 256 samples suffice for the energy: the exact-sinusoid rule E = pi*X*a1 is spectrally accurate,
// while the closed trapezoid of F dx over the same 256 samples underestimates E by (2 pi/M)^2/6
// (the loop's first harmonic dominates) -- ten times the stated accuracy.
TEST_F(DefaultSolverSettings, ExactSinusoidEnergyRemovesTheTrapezoidBias) {
  const Device device(WindshieldParams{}, ExcitationMode::kLongitudinal);
  const SolverOptions defaults;
  const double m = defaults.samples_per_period;
  const double trapezoid_bias = std::pow(2.0 * M_PI / m, 2) / 6.0;
  ASSERT_GT(trapezoid_bias, 10.0 * kStatedAccuracy);
  // The closed form holds for the first harmonic; the loop's higher harmonics shift it slightly.
  constexpr double kBiasShapeTolerance = 0.05;
  const std::vector<double> f = GridFrequencies();
  for (std::size_t i = 0; i < f.size(); i += 5) {
    const LoopResponse r = device.RespondSinusoid(f[i], 3e-3, defaults);
    ASSERT_TRUE(r.ok()) << r.message;
    PeriodicLoop loop = r.loop;
    ASSERT_TRUE(loop.exact_sinusoid);
    loop.exact_sinusoid = false;
    const double trapezoid = ComputeLoopMetrics(loop).energy_per_cycle;
    const double reference = grid_reference_->conditions[3 * f.size() + i].response.metrics.energy_per_cycle;
    EXPECT_NEAR(r.metrics.energy_per_cycle, reference, kStatedAccuracy * reference) << f[i] << " Hz";
    EXPECT_NEAR((reference - trapezoid) / reference, trapezoid_bias, kBiasShapeTolerance * trapezoid_bias)
        << f[i] << " Hz";
  }
}

TEST(DefaultSolverSettingsOnTheDefaultExperiment, EveryMetricWithinTheStatedAccuracyOfATightRun) {
  const ExperimentConfig config = LoadExperiment(std::string(PNEUSHIELD_SOURCE_DIR) + "/experiments/default.json");
  ASSERT_FALSE(config.variants.empty());
  // The shipped default experiment runs the default settings.
  EXPECT_EQ(ToJson(config.solver), ToJson(SolverOptions{}));
  double worst = 0.0;
  for (const Variant& v : config.variants) {
    nlohmann::json merged = config.raw;
    merged.erase("variants");
    merged.merge_patch(v.overrides);
    const ExperimentConfig variant = ParseExperiment(merged, config.source);
    const Device device = variant.MakeDevice();
    const auto& f = variant.excitation.frequencies_Hz;
    const auto& x = variant.excitation.amplitudes;
    const CharacterizationResult standard = Sweep(device, f, x, SolverOptions{});
    const CharacterizationResult reference = Sweep(device, f, x, TightSettings());
    worst = std::max(worst, WorstRelativeDifference(standard, reference, kStatedAccuracy, v.label));
  }
  RecordProperty("worst_relative_difference", Scientific(worst));
}

}  // namespace
}  // namespace pneushield
