#include "pneushield/design/objective.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <complex>

#include "pneushield/core/error.hpp"
#include "pneushield/design/target.hpp"

namespace pneushield {
namespace {

using ::testing::HasSubstr;

constexpr double kExact = 1e-14;

DesignProblem Problem(std::vector<double> amplitudes, std::vector<double> frequencies) {
  DesignProblem p;
  p.amplitudes_m = std::move(amplitudes);
  p.frequencies_Hz = std::move(frequencies);
  const std::size_t m = p.amplitudes_m.size() * p.frequencies_Hz.size();
  p.target_k_storage_N_per_m.assign(m, 1e6);
  p.target_c_eq_Ns_per_m.assign(m, 1e5);
  return p;
}

TEST(DesignObjective, NamesRoundTripAndUnknownNameListsTheValidOnes) {
  EXPECT_EQ(ObjectiveKindFromString("minimax"), ObjectiveKind::kMinimax);
  EXPECT_EQ(ToString(ObjectiveKind::kRelativeLeastSquares), "relative_least_squares");
  try {
    ObjectiveKindFromString("l1");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_STREQ(e.what(), "design.objective = \"l1\": unknown objective (valid: relative_least_squares, minimax)");
  }
}

TEST(DesignObjective, WeightedMeanSquaredAndMinimax) {
  DesignProblem p = Problem({0.001}, {1.0, 2.0});
  p.weights = {3.0, 1.0};
  const std::vector<double> ek = {0.1, -0.2}, ec = {0.0, 0.4};
  // (3*(0.01 + 0.04) + 1*(0 + 0.16)) / (2 * 4)
  EXPECT_NEAR(DesignEvaluator(p).Objective(ek, ec), (3 * 0.05 + 0.16) / 8.0, kExact);
  p.objective = ObjectiveKind::kMinimax;
  // max(3*0.1, 3*0.2, 1*0.4) / 3
  EXPECT_NEAR(DesignEvaluator(p).Objective(ek, ec), 0.2, kExact);
  p.weights = {1.0, 1.0};
  EXPECT_NEAR(DesignEvaluator(p).Objective(ek, ec), 0.4, kExact);  // the largest relative error
}

TEST(DesignObjective, InvalidProblemsNameTheRule) {
  DesignProblem p = Problem({0.001}, {1.0});
  p.weights = {0.0, 0.0};
  EXPECT_THROW(DesignEvaluator{p}, InputError);
  p = Problem({0.001}, {1.0});
  p.constraints.min_pressure_ratio = 1.5;
  try {
    DesignEvaluator{p};
    FAIL();
  } catch (const InputError& e) {
    EXPECT_STREQ(e.what(), "design.constraints.min_pressure_ratio = 1.5: must lie in [0, 1)");
  }
}

// Small-stroke oracle (README "Physics and numerics", "Small-signal (Zener) result"): in the laminar
// band the windshield is a Zener solid,
//   K* = N (K_lo + (K_hi - K_lo) i w tau/(1 + i w tau)),
// so a target built from the formula is matched by the model to the simulation's 1e-5.
TEST(DesignEvaluator, ZenerTargetIsMatchedAtSmallStroke) {
  WindshieldParams w;
  w.subunit_count = 3;
  const SubunitParams& s = w.subunit;
  const double p0 = w.ambient.pressure_Pa + s.charge_gauge_pressure_Pa, n = s.polytropic_exponent;
  const double r = 287.05, t0 = w.ambient.temperature_K, ae = s.effective_area_m2;
  const double k_hi = n * p0 * ae * ae / s.main_volume_m3;
  const double k_lo = n * p0 * ae * ae / (s.main_volume_m3 + s.aux_volume_m3);
  const Subunit subunit(s, w.ambient);
  const double g0 = subunit.SmallSignalConductance();
  const double tau = s.main_volume_m3 * s.aux_volume_m3 / (g0 * n * r * t0 * (s.main_volume_m3 + s.aux_volume_m3));
  // 1 um stroke: |Pa - Pb| ~ 40 Pa stays inside the laminar band (0.001*P0 = 600 Pa).
  DesignProblem p = Problem({1e-6}, LogSpacedFrequencies(0.5, 3.0, 4));
  for (std::size_t i = 0; i < p.frequencies_Hz.size(); ++i) {
    const double wt = 2.0 * M_PI * p.frequencies_Hz[i] * tau;
    const std::complex<double> iwt(0.0, wt);
    const std::complex<double> k = 3.0 * (k_lo + (k_hi - k_lo) * iwt / (1.0 + iwt));
    p.target_k_storage_N_per_m[i] = k.real();
    p.target_c_eq_Ns_per_m[i] = k.imag() / (2.0 * M_PI * p.frequencies_Hz[i]);
  }
  const DesignEvaluation e = DesignEvaluator(p).Evaluate(w);
  ASSERT_FALSE(e.failed) << e.failure_message;
  constexpr double kZenerRelTolerance = 2e-5;  // README "Small-signal (Zener) result": ~1e-5 in the laminar band
  EXPECT_LT(e.worst_stiffness_relative_error, kZenerRelTolerance);
  EXPECT_LT(e.worst_damping_relative_error, kZenerRelTolerance);
  EXPECT_LT(e.objective, kZenerRelTolerance * kZenerRelTolerance);
  EXPECT_GT(e.constraints.min_pressure_ratio, s.laminar_pressure_ratio);
}

TEST(DesignEvaluator, ConstraintValuesAndSignedMargins) {
  WindshieldParams w;
  w.subunit_count = 4;
  DesignProblem p = Problem({0.001}, {1.0, 2.0});
  const double volume = 4 * (w.subunit.main_volume_m3 + w.subunit.aux_volume_m3);
  EXPECT_DOUBLE_EQ(TotalVolume(w), volume);
  const DesignEvaluation free = DesignEvaluator(p).Evaluate(w);
  ASSERT_FALSE(free.failed);
  EXPECT_TRUE(free.constraints.feasible);
  EXPECT_EQ(free.constraints.relative_violation, 0.0);
  EXPECT_GT(free.constraints.max_pressure_swing_Pa, 0.0);
  EXPECT_LT(free.constraints.min_pressure_ratio, 1.0);

  p.constraints.max_total_volume_m3 = 0.5 * volume;
  p.constraints.min_pressure_ratio = 0.5 * (1.0 + free.constraints.min_pressure_ratio);
  p.constraints.max_pressure_swing_Pa = 2.0 * free.constraints.max_pressure_swing_Pa;
  const DesignEvaluation tight = DesignEvaluator(p).Evaluate(w);
  EXPECT_FALSE(tight.constraints.feasible);
  EXPECT_DOUBLE_EQ(tight.constraints.volume_margin_m3, -0.5 * volume);
  EXPECT_LT(tight.constraints.pressure_ratio_margin, 0.0);
  EXPECT_GT(tight.constraints.pressure_swing_margin_Pa, 0.0);
  const double expected_violation =
      1.0 + (p.constraints.min_pressure_ratio - free.constraints.min_pressure_ratio) / p.constraints.min_pressure_ratio;
  EXPECT_NEAR(tight.constraints.relative_violation, expected_violation, 1e-12);
  EXPECT_EQ(tight.objective, free.objective);  // constraints never change J itself
}

TEST(DesignEvaluator, InvalidOrFailingDesignsAreMarkedNotThrown) {
  const DesignProblem p = Problem({0.001}, {1.0});
  WindshieldParams w;
  w.subunit.aux_volume_m3 = -1.0;
  const DesignEvaluation bad = DesignEvaluator(p).Evaluate(w);
  EXPECT_TRUE(bad.failed);
  EXPECT_EQ(bad.failure_message, "windshield.subunit.aux_volume_m3 = -1: must be > 0");
  EXPECT_TRUE(std::isinf(bad.objective));
  EXPECT_FALSE(bad.constraints.feasible);

  DesignProblem starved = p;
  starved.solver.method = PssMethod::kCycling;
  starved.solver.max_periods = 1;  // cannot converge: a numerical failure, reported
  const DesignEvaluation failed = DesignEvaluator(starved).Evaluate(WindshieldParams{});
  EXPECT_TRUE(failed.failed);
  EXPECT_THAT(failed.failure_message, HasSubstr("1 Hz, 0.001 m: "));
}

// Justifies using the config's solver settings (the defaults: rtol 1e-8, 256 samples) for the
// objective: tighter settings change J by far less than any figure a designer reads. The sample count
// no longer biases C_eq: the loop energy of a simulated sinusoid is pi*X*a1, exact for that stroke
// (the closed trapezoid of F dx it replaced biased C_eq by (2 pi/256)^2/6 = 1e-4 at 256 samples).
TEST(DesignEvaluator, ObjectiveIsConvergedAtTheDefaultSolverSettings) {
  WindshieldParams w;
  w.subunit_count = 5;
  DesignProblem p = Problem({0.001}, LogSpacedFrequencies(0.5, 3.0, 3));
  const double j_default = DesignEvaluator(p).Evaluate(w).objective;
  p.solver.rtol = 1e-11;
  p.solver.samples_per_period = 8192;
  const double j_tight = DesignEvaluator(p).Evaluate(w).objective;
  constexpr double kConvergedRelTolerance = 1e-5;
  EXPECT_NEAR(j_default, j_tight, kConvergedRelTolerance * j_tight);
  p.solver.rtol = 1e-9;
  p.solver.samples_per_period = 256;
  const double j_few_samples = DesignEvaluator(p).Evaluate(w).objective;
  EXPECT_NEAR(j_few_samples, j_tight, kConvergedRelTolerance * j_tight);
}

}  // namespace
}  // namespace pneushield
