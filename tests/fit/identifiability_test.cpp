// Identifiability diagnostics on Jacobians with known structure (no simulation).
#include "pneushield/fit/identifiability.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace pneushield {
namespace {

// Columns as functions of the row index: a well-posed pair, an exactly proportional pair and a
// nearly proportional pair.
std::vector<double> Jacobian(std::size_t rows, double (*a)(double), double (*b)(double)) {
  std::vector<double> j;
  for (std::size_t i = 0; i < rows; ++i) {
    const double t = static_cast<double>(i) / rows;
    j.push_back(a(t));
    j.push_back(b(t));
  }
  return j;
}

const std::vector<std::string> kNames = {"discharge_coefficient", "orifice_diameter_m"};
const std::vector<bool> kLog = {true, true};
const std::vector<double> kScales = {1.0, 1.0};

TEST(Identifiability, WellPosedPairIsIdentifiable) {
  const auto j = Jacobian(100, [](double t) { return std::sin(6.0 * t); }, [](double t) { return std::cos(6.0 * t); });
  const IdentifiabilityReport r = AnalyzeIdentifiability(j, 100, kNames, kLog, kScales, 0.01);
  EXPECT_TRUE(r.identifiable);
  EXPECT_FALSE(r.rank_deficient);
  EXPECT_EQ(r.rank, 2);
  EXPECT_LT(r.condition_number, 3.0);
  EXPECT_TRUE(r.warnings.empty());
  // sigma_min ~ sqrt(50): the weakest direction's standard error is s/sigma_min.
  EXPECT_NEAR(r.weakest_direction_std_error, 0.01 / r.singular_values.back(), 1e-15);
}

TEST(Identifiability, ProductOnlyPairIsRankDeficientWithTheProductPreservingDirection) {
  // d r/d ln(Cd) = g, d r/d ln(d) = 2 g: only Cd*d^2 is determined.
  const auto j = Jacobian(50, [](double t) { return std::exp(-t); }, [](double t) { return 2.0 * std::exp(-t); });
  const IdentifiabilityReport r = AnalyzeIdentifiability(j, 50, kNames, kLog, kScales, 1.0);
  EXPECT_TRUE(r.rank_deficient);
  EXPECT_FALSE(r.identifiable);
  EXPECT_EQ(r.rank, 1);
  EXPECT_EQ(r.involved, kNames);
  ASSERT_EQ(r.weakest_direction.size(), 2u);
  EXPECT_NEAR(r.weakest_direction[0].component, 2.0 / std::sqrt(5.0), 1e-12);
  EXPECT_NEAR(r.weakest_direction[1].component, -1.0 / std::sqrt(5.0), 1e-12);
  EXPECT_EQ(r.weakest_direction_text, "+0.894 ln(discharge_coefficient) -0.447 ln(orifice_diameter_m)");
  ASSERT_EQ(r.warnings.size(), 1u);
  EXPECT_EQ(r.warnings[0],
            "discharge_coefficient and orifice_diameter_m cannot be separated by these data: the fit determines only a "
            "combination of them (moving along +0.894 ln(discharge_coefficient) -0.447 ln(orifice_diameter_m) leaves "
            "the simulated loops unchanged); fix all but one of them, or add tests that tell them apart");
}

TEST(Identifiability, NearlyProportionalPairIsFlaggedByItsStandardError) {
  // Columns differ by 1e-4 of their size: full rank, but the weak combination's standard error
  // s/sigma_min decides: > 1 not determined, (0.1, 1] poorly determined, below that fine.
  const auto j = Jacobian(50, [](double t) { return 1.0 + t; }, [](double t) { return (1.0 + t) * (1.0 + 1e-4 * t); });
  const IdentifiabilityReport bad = AnalyzeIdentifiability(j, 50, kNames, kLog, kScales, 1.0);
  EXPECT_FALSE(bad.rank_deficient);
  EXPECT_FALSE(bad.identifiable);
  EXPECT_NE(bad.warnings[0].find("almost unchanged"), std::string::npos);
  const double sigma_min = bad.singular_values.back();
  EXPECT_GT(sigma_min, 1e-7 * bad.singular_values.front());
  const IdentifiabilityReport poor = AnalyzeIdentifiability(j, 50, kNames, kLog, kScales, 0.5 * sigma_min);
  EXPECT_TRUE(poor.identifiable);
  ASSERT_EQ(poor.warnings.size(), 1u);
  EXPECT_NE(poor.warnings[0].find("poorly determined"), std::string::npos);
  const IdentifiabilityReport fine = AnalyzeIdentifiability(j, 50, kNames, kLog, kScales, 0.01 * sigma_min);
  EXPECT_TRUE(fine.identifiable);
  EXPECT_TRUE(fine.warnings.empty());
}

TEST(Identifiability, StronglyCorrelatedPairsAreNamed) {
  const auto j = Jacobian(100, [](double t) { return std::sin(6.0 * t); }, [](double t) { return std::cos(6.0 * t); });
  const std::vector<double> correlation = {1.0, -0.995, -0.995, 1.0};
  const IdentifiabilityReport r = AnalyzeIdentifiability(j, 100, kNames, kLog, kScales, 0.01, correlation);
  ASSERT_EQ(r.warnings.size(), 1u);
  EXPECT_EQ(r.warnings[0],
            "discharge_coefficient and orifice_diameter_m are strongly correlated (-0.9950): their estimates trade off "
            "against each other");
}

TEST(Identifiability, LinearCoordinatesAreNamedWithTheirScale) {
  const auto j = Jacobian(20, [](double t) { return t; }, [](double t) { return 3.0 * t; });
  const IdentifiabilityReport r =
      AnalyzeIdentifiability(j, 20, {"polytropic_exponent", "effective_area_slope_m"}, {true, false}, {1.0, 2.0}, 1.0);
  EXPECT_EQ(r.weakest_direction_text, "+0.949 ln(polytropic_exponent) -0.316 effective_area_slope_m/2");
}

}  // namespace
}  // namespace pneushield
