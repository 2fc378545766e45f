// Parameter identification: recovery of known parameters from data the model generated (Ceres
// examples/nist.cc style), with and without noise, uncertainty coverage over noise seeds,
// robustness in failing regions, and identifiability diagnostics.
#include "pneushield/fit/fitter.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>

#include "fit_test_support.hpp"
#include "pneushield/preprocess/loop_preprocess.hpp"

namespace pneushield {
namespace {

using fit_test::SimulatedCondition;

// The prototype subunit of the synthetic set (sizing example with a rolling-lobe area slope).
FitModel Prototype(double cd, double n, double slope) {
  FitModel model;
  model.windshield.subunit.discharge_coefficient = cd;
  model.windshield.subunit.polytropic_exponent = n;
  model.windshield.subunit.effective_area_slope_m = slope;
  return model;
}

constexpr double kTrueCd = 0.62, kTrueN = 1.25, kTrueSlope = 0.5;

// Starts at least 30 % from the truth: Cd 0.43 (-31 %), n 1.63 (+30 %), slope 0.2 (-60 %).
std::vector<FreeParameter> PrototypeFree() {
  return {{"discharge_coefficient", 0.43, 0.2, 1.0, true},
          {"polytropic_exponent", 1.63, 1.0, 1.67, true},
          {"effective_area_slope_m", 0.2, -2.0, 2.0, false}};
}

// Conditions spanning the orifice's damping peak and both stiffness plateaus.
struct Condition {
  double frequency_Hz, amplitude_m, phase_rad;
};
const std::vector<Condition> kPrototypeConditions = {
    {0.5, 1e-3, 0.0}, {1.5, 3e-3, 0.4}, {3.0, 2e-3, 1.1}, {6.0, 0.5e-3, -0.6}};

TEST(Fitter, NoiseFreeRecoveryToOneMillionthWithEitherJacobian) {
  // Data and fit use the same model with tight tolerances; the minimum sits at the truth up to the
  // integration error (~1e-10 relative), so 1e-6 tests the optimiser's convergence, not luck.
  constexpr double kRecoveryTolerance = 1e-6;
  SolverOptions solver;
  solver.rtol = 1e-11;
  solver.atol_Pa = 1e-7;
  solver.pss_tolerance = 1e-12;
  const FitModel truth = Prototype(kTrueCd, kTrueN, kTrueSlope);
  std::vector<FitCondition> conditions;
  for (const Condition& c : kPrototypeConditions)
    conditions.push_back(SimulatedCondition(truth, c.frequency_Hz, c.amplitude_m, c.phase_rad, 64, 0.0, 0, solver));
  const FitModel base = Prototype(0.65, 1.4, 0.0);
  FitOptions options;
  options.residuals.solver = solver;
  options.function_tolerance = 1e-14;
  options.parameter_tolerance = 1e-12;
  options.gradient_tolerance = 1e-16;
  const double truths[] = {kTrueCd, kTrueN, kTrueSlope};
  std::vector<double> estimates[2];
  for (FitJacobian jacobian : {FitJacobian::kSensitivity, FitJacobian::kCentral}) {
    options.residuals.jacobian = jacobian;
    const FitResult r = FitParameters(base, PrototypeFree(), conditions, options);
    SCOPED_TRACE(ToString(jacobian));
    EXPECT_TRUE(r.converged) << r.termination << ": " << r.message;
    EXPECT_EQ(r.simulation_failures, 0);
    ASSERT_EQ(r.parameters.size(), 3u);
    for (std::size_t k = 0; k < 3; ++k) {
      EXPECT_NEAR(r.parameters[k].value, truths[k], kRecoveryTolerance * std::abs(truths[k])) << r.parameters[k].name;
      estimates[jacobian == FitJacobian::kCentral].push_back(r.parameters[k].value);
    }
    EXPECT_LT(r.rms_residual_N, 1e-5);  // N, on forces of kN
    for (const ConditionFit& c : r.conditions) EXPECT_GT(c.r_squared, 1.0 - 1e-12);
    EXPECT_TRUE(r.identifiability.identifiable);
  }
  for (std::size_t k = 0; k < 3; ++k)
    EXPECT_NEAR(estimates[0][k], estimates[1][k], kRecoveryTolerance * std::abs(truths[k]));
}

// Lab-style records of the prototype (1 kHz, Gaussian noise, drift, 0.1 N logging, recorded after
// the start-up transient) through the measurement preprocessing, as the fit command sees them.
constexpr double kForceNoiseN = 40.0;     // sd per sample, ~2-4 % of the force amplitudes
constexpr double kForceDriftNPerS = 2.0;  // sensor drift: its slope is removed by preprocessing,
                                          // the offset it leaves is fitted per condition
constexpr double kSampleRateHz = 1000.0;
constexpr double kCycles = 10.0;
constexpr double kSettleCycles = 20.0;    // the sealed subunit's slow mass-redistribution mode

std::vector<FitCondition> PreprocessedConditions(const std::vector<TimeResponse>& clean, std::uint64_t seed,
                                                 int phase_bins) {
  std::vector<FitCondition> out;
  PreprocessOptions pre;
  pre.phase_bins = phase_bins;
  for (std::size_t i = 0; i < clean.size(); ++i) {
    const Measurement m = fit_test::NoisyRecord(clean[i], kForceNoiseN, kForceDriftNPerS, seed * 1000003ULL + i,
                                                "condition " + std::to_string(i));
    out.push_back(MakeFitCondition(PreprocessMeasurement(m, pre), FitWeights::kNoise));
  }
  return out;
}

std::vector<TimeResponse> CleanRecords(const FitModel& truth, const std::vector<Condition>& grid) {
  std::vector<TimeResponse> out;
  for (const Condition& c : grid)
    out.push_back(fit_test::CleanRecord(truth, c.frequency_Hz, c.amplitude_m, kCycles, kSampleRateHz, kSettleCycles));
  return out;
}

TEST(Fitter, NoisyRecoveryAndStandardErrorCoverageOverTwentySeeds) {
  // Coverage: the reported standard errors must describe the actual scatter of the estimates over
  // noise realisations (issue: within a factor 1.5 of the spread over >= 20 seeds), and every
  // estimate must lie within 3 standard errors of the truth.
  constexpr int kSeeds = 20;
  constexpr double kWithinStandardErrors = 3.0;
  constexpr double kCoverageFactor = 1.5;
  const FitModel truth = Prototype(kTrueCd, kTrueN, kTrueSlope);
  const FitModel base = Prototype(0.65, 1.4, 0.0);
  FitOptions options;
  options.residuals.solver.samples_per_period = 128;
  const double truths[] = {kTrueCd, kTrueN, kTrueSlope};
  std::vector<std::vector<double>> estimates(3), std_errors(3);
  const auto t0 = std::chrono::steady_clock::now();
  const std::vector<TimeResponse> clean = CleanRecords(truth, kPrototypeConditions);
  for (int seed = 1; seed <= kSeeds; ++seed) {
    const std::vector<FitCondition> conditions = PreprocessedConditions(clean, seed, 128);
    const FitResult r = FitParameters(base, PrototypeFree(), conditions, options);
    ASSERT_TRUE(r.converged) << "seed " << seed << ": " << r.message;
    EXPECT_FALSE(r.poor_fit) << "seed " << seed;
    for (std::size_t k = 0; k < 3; ++k) {
      const ParameterEstimate& p = r.parameters[k];
      ASSERT_TRUE(p.has_std_error) << p.name;
      EXPECT_LT(std::abs(p.value - truths[k]), kWithinStandardErrors * p.std_error)
          << "seed " << seed << ": " << p.name << " = " << p.value << " +- " << p.std_error;
      EXPECT_LT(p.ci95_lower, p.value);
      EXPECT_GT(p.ci95_upper, p.value);
      estimates[k].push_back(p.value);
      std_errors[k].push_back(p.std_error);
    }
    // With noise weights the residual variance estimates the noise variance (1 when right).
    EXPECT_NEAR(r.residual_variance, 1.0, 0.35) << "seed " << seed;
  }
  std::printf("coverage: %d fits in %.1f s\n", kSeeds,
              std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
  for (std::size_t k = 0; k < 3; ++k) {
    double mean = 0.0, mean_se = 0.0;
    for (int s = 0; s < kSeeds; ++s) {
      mean += estimates[k][s] / kSeeds;
      mean_se += std_errors[k][s] / kSeeds;
    }
    double var = 0.0;
    for (double e : estimates[k]) var += (e - mean) * (e - mean) / (kSeeds - 1);
    const double spread = std::sqrt(var);
    std::printf("%s: mean %.6g (truth %.6g), spread %.4g, mean standard error %.4g\n", PrototypeFree()[k].name.c_str(),
                mean, truths[k], spread, mean_se);
    EXPECT_LT(mean_se, kCoverageFactor * spread) << PrototypeFree()[k].name;
    EXPECT_GT(mean_se, spread / kCoverageFactor) << PrototypeFree()[k].name;
  }
}

}  // namespace
}  // namespace pneushield
