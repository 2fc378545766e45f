// FormatNumber: the shortest %g text (at least 6 significant digits) that reads back as the same double.
// Oracle: the plain search over every precision from 6 to 17.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <limits>
#include <random>
#include <string>

#include "pneushield/core/error.hpp"

namespace pneushield {
namespace {

std::string ShortestByFullSearch(double value) {
  char buffer[64];
  for (int precision = 6; precision <= 17; ++precision) {
    std::snprintf(buffer, sizeof buffer, "%.*g", precision, value);
    if (std::strtod(buffer, nullptr) == value) break;
  }
  return buffer;
}

TEST(FormatNumber, SameTextAsTheFullPrecisionSearchAndReadsBack) {
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> mantissa(-1.0, 1.0);
  std::uniform_int_distribution<int> exponent(-300, 300);
  std::uniform_int_distribution<std::uint64_t> bits;
  int checked = 0;
  for (int i = 0; i < 200000; ++i) {
    double value;
    switch (i % 4) {
      case 0: value = mantissa(rng) * std::pow(10.0, exponent(rng)); break;
      case 1: value = std::round(mantissa(rng) * 1e6) / 1e3; break;  // short decimals: 6-digit floor
      case 2: {
        const std::uint64_t b = bits(rng);
        std::memcpy(&value, &b, sizeof value);
        break;
      }
      default: value = std::ldexp(1.0, exponent(rng) / 2) * (i % 8 == 3 ? 1.0 : -1.0); break;  // powers of two
    }
    if (!std::isfinite(value)) continue;
    const std::string text = FormatNumber(value);
    ASSERT_EQ(text, ShortestByFullSearch(value)) << "bits of value " << i;
    ASSERT_EQ(std::strtod(text.c_str(), nullptr), value) << text;
    ++checked;
  }
  EXPECT_GT(checked, 190000);
  EXPECT_EQ(FormatNumber(0.0), "0");
  EXPECT_EQ(FormatNumber(1e-8), "1e-08");
  EXPECT_EQ(FormatNumber(0.1), "0.1");
  EXPECT_EQ(FormatNumber(std::numeric_limits<double>::quiet_NaN()), "nan");
  EXPECT_EQ(FormatNumber(-std::numeric_limits<double>::infinity()), "-inf");
}

}  // namespace
}  // namespace pneushield
