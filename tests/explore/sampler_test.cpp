#include "pneushield/explore/sampler.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <functional>
#include <map>
#include <set>

#include "input_error_message.hpp"
#include "pneushield/core/error.hpp"

namespace pneushield {
namespace {

std::vector<ExploreVariable> TwoContinuous() {
  return {{"orifice_diameter_m", 0.001, 0.003, false}, {"aux_volume_m3", 0.002, 0.008, false}};
}

// Stratum of u among n equal bins of [0, 1).
long Bin(double u, long n) { return static_cast<long>(std::floor(u * static_cast<double>(n))); }

TEST(GridSampler, LastVariableVariesFastestAndBoundsAreExact) {
  SamplerOptions options;
  options.type = SamplerType::kGrid;
  options.points_per_variable = 3;
  const std::vector<ExploreVariable> vars = {{"orifice_diameter_m", 0.001, 0.003, false},
                                             {"subunit_count", 3, 4, true}};
  const auto points = GenerateDesignPoints(vars, options);
  // subunit_count has 2 integers only, so it takes 2 levels, not 3.
  const std::vector<std::vector<double>> expected = {{0.001, 3}, {0.001, 4}, {0.002, 3},
                                                     {0.002, 4}, {0.003, 3}, {0.003, 4}};
  EXPECT_EQ(points, expected);
  EXPECT_EQ(SampleCount(vars, options), 6);
}

TEST(GridSampler, IntegerLevelsAreDistinctEvenlySpreadIntegers) {
  SamplerOptions options;
  options.type = SamplerType::kGrid;
  options.points_per_variable = 4;
  const auto points = GenerateDesignPoints({{"subunit_count", 1, 10, true}}, options);
  ASSERT_EQ(points.size(), 4u);
  EXPECT_EQ((std::vector<double>{points[0][0], points[1][0], points[2][0], points[3][0]}),
            (std::vector<double>{1, 4, 7, 10}));
}

TEST(GridSampler, OneLevelIsTheMidpoint) {
  SamplerOptions options;
  options.type = SamplerType::kGrid;
  options.points_per_variable = 1;
  const auto points = GenerateDesignPoints(TwoContinuous(), options);
  ASSERT_EQ(points.size(), 1u);
  EXPECT_DOUBLE_EQ(points[0][0], 0.002);
  EXPECT_DOUBLE_EQ(points[0][1], 0.005);
}

TEST(GridSampler, TooLargeGridIsRejected) {
  SamplerOptions options;
  options.type = SamplerType::kGrid;
  options.points_per_variable = 1000;
  std::vector<ExploreVariable> vars = TwoContinuous();
  vars.push_back({"main_volume_m3", 1e-4, 1e-3, false});
  EXPECT_EQ(testing::InputErrorMessage([&] { GenerateDesignPoints(vars, options); }),
            "explore.sampler.points_per_variable = 1000: a grid over 3 variables would exceed 10000000 points");
}

// A Latin hypercube puts exactly one point in each of the n strata of every variable.
TEST(LatinHypercubeSampler, OnePointPerStratumInEveryDimension) {
  SamplerOptions options;
  options.type = SamplerType::kLatinHypercube;
  options.count = 50;
  options.seed = 3;
  const auto u = SampleUnitCube(4, options);
  ASSERT_EQ(u.size(), 50u);
  for (int d = 0; d < 4; ++d) {
    std::set<long> bins;
    for (const auto& p : u) {
      ASSERT_GE(p[d], 0.0);
      ASSERT_LT(p[d], 1.0);
      bins.insert(Bin(p[d], 50));
    }
    EXPECT_EQ(bins.size(), 50u) << "dimension " << d;
  }
}

// The sequence for a fixed seed never changes: pinned values guard against a change of engine or
// of the mapping (std::mt19937_64's output is fixed by the C++ standard, so these hold everywhere).
TEST(LatinHypercubeSampler, SequenceIsStableForAFixedSeed) {
  SamplerOptions options;
  options.type = SamplerType::kLatinHypercube;
  options.count = 8;
  options.seed = 42;
  const auto a = SampleUnitCube(2, options);
  EXPECT_EQ(a, SampleUnitCube(2, options));
  options.seed = 43;
  EXPECT_NE(a, SampleUnitCube(2, options));
  options.seed = 42;
  // Golden values (printed once with %.17g).
  EXPECT_EQ(a[0][0], 0.92161096243202312);
  EXPECT_EQ(a[0][1], 0.67815686146525112);
  EXPECT_EQ(a[7][1], 0.015314761408558461);
}

// The first 2^m points of a Sobol sequence are a (0, m, 1)-net in each coordinate: one point per
// interval [k/2^m, (k+1)/2^m). A digital shift (XOR) permutes those intervals, so the property holds
// for every seed. Coordinates 1 and 2 of Sobol's construction form a (0, m, 2)-net as well: every
// 2^a x 2^b box with a + b = m holds exactly one point.
TEST(SobolSampler, NetPropertyHoldsForEverySeed) {
  for (std::uint64_t seed : {0u, 7u, 12345u}) {
    SamplerOptions options;
    options.type = SamplerType::kSobol;
    options.count = 64;
    options.seed = seed;
    const auto u = SampleUnitCube(5, options);
    for (int d = 0; d < 5; ++d) {
      std::set<long> bins;
      for (const auto& p : u) bins.insert(Bin(p[d], 64));
      EXPECT_EQ(bins.size(), 64u) << "seed " << seed << " dimension " << d;
    }
    for (int a = 0; a <= 6; ++a) {
      std::set<std::pair<long, long>> boxes;
      for (const auto& p : u) boxes.insert({Bin(p[0], 1L << a), Bin(p[1], 1L << (6 - a))});
      EXPECT_EQ(boxes.size(), 64u) << "seed " << seed << " boxes 2^" << a << " x 2^" << 6 - a;
    }
  }
}

TEST(SobolSampler, SequenceIsStableForAFixedSeed) {
  SamplerOptions options;
  options.type = SamplerType::kSobol;
  options.count = 16;
  options.seed = 7;
  const auto a = SampleUnitCube(3, options);
  EXPECT_EQ(a, SampleUnitCube(3, options));
  options.seed = 8;
  EXPECT_NE(a, SampleUnitCube(3, options));
  // Every coordinate is a multiple of 2^-30 (GSL's Sobol resolution), shifted exactly.
  for (const auto& p : a)
    for (double x : p) EXPECT_EQ(x * 1073741824.0, std::floor(x * 1073741824.0));
  EXPECT_EQ(a[0][0], 0.75438530370593071);
  EXPECT_EQ(a[1][2], 0.61741428077220917);
  EXPECT_EQ(a[15][1], 0.011801202781498432);
}

TEST(SobolSampler, IntegerVariableGetsEveryValueEquallyOften) {
  SamplerOptions options;
  options.type = SamplerType::kSobol;
  options.count = 64;
  options.seed = 5;
  const auto points = GenerateDesignPoints({{"orifice_diameter_m", 0.001, 0.003, false}, {"subunit_count", 3, 6, true}},
                                           options);
  std::map<double, int> counts;
  for (const auto& p : points) {
    ++counts[p[1]];
    EXPECT_GE(p[0], 0.001);
    EXPECT_LE(p[0], 0.003);
  }
  EXPECT_EQ(counts, (std::map<double, int>{{3, 16}, {4, 16}, {5, 16}, {6, 16}}));
}

TEST(SobolSampler, TooManyDimensionsIsAnInputError) {
  SamplerOptions options;
  options.type = SamplerType::kSobol;
  EXPECT_EQ(MaxSobolDimension(), 40);
  EXPECT_EQ(testing::InputErrorMessage([&] { SampleUnitCube(41, options); }),
            "explore.sampler.type = \"sobol\": at most 40 variables (got 41)");
}

TEST(SamplerOptions, InvalidValuesNameKeyValueAndRule) {
  EXPECT_EQ(testing::InputErrorMessage([] { SamplerTypeFromString("random"); }),
            "explore.sampler.type = \"random\": unknown sampler (valid: grid, latin_hypercube, sobol)");
  SamplerOptions options;
  options.type = SamplerType::kLatinHypercube;
  options.count = 0;
  std::string why;
  EXPECT_FALSE(options.IsValid(&why));
  EXPECT_EQ(why, "explore.sampler.count = 0: must be in [1, 10000000]");
  options.type = SamplerType::kGrid;
  options.points_per_variable = 0;
  EXPECT_FALSE(options.IsValid(&why));
  EXPECT_EQ(why, "explore.sampler.points_per_variable = 0: must be in [1, 100000]");
}

TEST(SamplerBounds, InvalidBoundsNameTheVariable) {
  SamplerOptions options;
  EXPECT_EQ(testing::InputErrorMessage([&] { GenerateDesignPoints({{"aux_volume_m3", 0.008, 0.002, false}}, options); }),
            "explore.variables.aux_volume_m3 = [0.008, 0.002]: lower bound must not exceed the upper bound");
  EXPECT_EQ(testing::InputErrorMessage([&] { GenerateDesignPoints({{"subunit_count", 2.5, 6, true}}, options); }),
            "explore.variables.subunit_count = [2.5, 6]: an integer variable takes integer bounds");
  EXPECT_EQ(testing::InputErrorMessage([&] { GenerateDesignPoints({}, options); }),
            "explore.variables = {}: must name at least one design variable");
}

}  // namespace
}  // namespace pneushield
