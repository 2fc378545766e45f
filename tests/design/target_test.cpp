#include "pneushield/design/target.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>

#include "input_error_message.hpp"
#include "pneushield/core/error.hpp"

namespace pneushield {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;

// Interpolation and table lookups are exact arithmetic on given numbers.
constexpr double kExact = 1e-12;
// Maxwell loops are ellipses (linear law): the energy of a simulated sinusoid is exact (pi*X*a1), so
// what is left is the default solver settings' stated accuracy, 1e-5.
constexpr double kMaxwellRelTolerance = 1e-5;
// Measured loops: 256 phase bins bias the energy by (2 pi/256)^2/6 = 1.0e-4; cubic resampling < 1e-5.
constexpr double kMeasuredRelTolerance = 1e-3;

nlohmann::json Row(double f, double k, double c) {
  return {{"frequency_Hz", f}, {"k_storage_N_per_m", k}, {"c_eq_Ns_per_m", c}};
}

class TempDir {
 public:
  TempDir() {
    static int counter = 0;
    path_ = fs::temp_directory_path() / ("pneushield_target_test_" + std::to_string(::getpid()) + "_" +
                                         std::to_string(counter++));
    fs::remove_all(path_);
    fs::create_directories(path_);
  }
  ~TempDir() { fs::remove_all(path_); }
  const fs::path& path() const { return path_; }

 private:
  fs::path path_;
};

TEST(LogSpacedFrequencies, EndpointsExactAndGeometric) {
  const auto f = LogSpacedFrequencies(0.5, 3.0, 4);
  ASSERT_EQ(f.size(), 4u);
  EXPECT_EQ(f.front(), 0.5);
  EXPECT_EQ(f.back(), 3.0);
  EXPECT_NEAR(f[1] / f[0], f[2] / f[1], kExact);
  EXPECT_NEAR(LogSpacedFrequencies(1.0, 4.0, 1)[0], 2.0, kExact);
}

TEST(DesignTarget, TableInterpolatesInLogLog) {
  const nlohmann::json section = {{"table", {Row(1.0, 1e6, 1e5), Row(4.0, 3e6, 5e4)}}};
  const DesignTarget t = ParseDesignTarget(section, "design.target");
  EXPECT_EQ(t.source, TargetSource::kTable);
  // Band [1, 4] with 3 points: 1, 2, 4 Hz; 2 Hz is halfway in log f and two points make PCHIP a
  // straight line in log-log: the geometric mean.
  const DesignTargetValues v = EvaluateTarget(t, {0.001}, LogSpacedFrequencies(1.0, 4.0, 3), {});
  ASSERT_EQ(v.frequencies_Hz.size(), 3u);
  EXPECT_NEAR(v.k_storage_N_per_m[1], std::sqrt(3.0) * 1e6, 2e6 * kExact);
  EXPECT_NEAR(v.c_eq_Ns_per_m[1], std::sqrt(5e9), 7.5e4 * kExact);
  EXPECT_EQ(v.k_storage_N_per_m[2], 3e6);
  EXPECT_TRUE(v.dropped_frequencies_Hz.empty());
  // Round trip of the resolved section.
  const DesignTarget again = ParseDesignTarget(t.ToJson(), "design.target");
  EXPECT_EQ(again.points.size(), 2u);
}

// PCHIP in log-log is exact for power laws (here K' ~ f^0.7, C_eq ~ f^-1.3) and follows a Maxwell
// damper tabulated at 0.25, 0.5, 1, 2, 3, 5, 10 Hz to 0.5 % over the band.
TEST(DesignTarget, TableInterpolationIsExactForPowerLawsAndCloseForAMaxwellDamper) {
  nlohmann::json power = nlohmann::json::array(), maxwell = nlohmann::json::array();
  const double ks = 8.82e6, c = 2452.5e3;
  for (double f : {0.25, 0.5, 1.0, 2.0, 3.0, 5.0, 10.0}) {
    power.push_back(Row(f, 1e6 * std::pow(f, 0.7), 1e5 * std::pow(f, -1.3)));
    const double wt = 2 * M_PI * f * c / ks;
    maxwell.push_back(Row(f, ks * wt * wt / (1 + wt * wt), c / (1 + wt * wt)));
  }
  const auto band = LogSpacedFrequencies(0.5, 3.0, 6);
  const DesignTargetValues p = EvaluateTarget(ParseDesignTarget({{"table", power}}, "design.target"), {0.001}, band, {});
  const DesignTargetValues m = EvaluateTarget(ParseDesignTarget({{"table", maxwell}}, "design.target"), {0.001}, band, {});
  constexpr double kPowerLawRelTolerance = 1e-12;
  constexpr double kMaxwellTableRelTolerance = 0.005;
  for (std::size_t i = 0; i < band.size(); ++i) {
    const double f = band[i];
    EXPECT_NEAR(p.k_storage_N_per_m[i] / (1e6 * std::pow(f, 0.7)), 1.0, kPowerLawRelTolerance);
    EXPECT_NEAR(p.c_eq_Ns_per_m[i] / (1e5 * std::pow(f, -1.3)), 1.0, kPowerLawRelTolerance);
    const double wt = 2 * M_PI * f * c / ks;
    EXPECT_NEAR(m.k_storage_N_per_m[i] / (ks * wt * wt / (1 + wt * wt)), 1.0, kMaxwellTableRelTolerance) << f;
    EXPECT_NEAR(m.c_eq_Ns_per_m[i] / (c / (1 + wt * wt)), 1.0, kMaxwellTableRelTolerance) << f;
  }
}

TEST(DesignTarget, BandPointsOutsideTheTableAreDroppedNotExtrapolated) {
  const nlohmann::json section = {{"table", {Row(1.0, 1e6, 1e5), Row(2.0, 2e6, 1e5)}}};
  const DesignTarget t = ParseDesignTarget(section, "design.target");
  const DesignTargetValues v = EvaluateTarget(t, {0.001}, LogSpacedFrequencies(0.5, 4.0, 4), {});
  // Grid 0.5, 1, 2, 4 Hz: 0.5 and 4 lie outside [1, 2].
  ASSERT_EQ(v.frequencies_Hz.size(), 2u);
  EXPECT_NEAR(v.frequencies_Hz[0], 1.0, kExact);
  EXPECT_EQ(v.dropped_frequencies_Hz.size(), 2u);
}

TEST(DesignTarget, TableWithNoPointsInTheBandIsAnInputError) {
  const nlohmann::json section = {{"table", {Row(5.0, 1e6, 1e5), Row(10.0, 2e6, 1e5)}}};
  const DesignTarget t = ParseDesignTarget(section, "design.target");
  EXPECT_EQ(testing::InputErrorMessage([&] { EvaluateTarget(t, {0.001}, LogSpacedFrequencies(0.5, 3.0, 4), {}); }),
            "design.target.table: no target points in the band design.band_Hz = [0.5, 3] Hz (the target covers 5 "
            "to 10 Hz)");
}

TEST(DesignTarget, SinglePointInTheBandIsUsedAsIs) {
  const nlohmann::json section = {{"table", {Row(1.3, 1e6, 1e5)}}};
  const DesignTargetValues v =
      EvaluateTarget(ParseDesignTarget(section, "design.target"), {0.001}, LogSpacedFrequencies(0.5, 3.0, 4), {});
  ASSERT_EQ(v.frequencies_Hz.size(), 1u);
  EXPECT_EQ(v.frequencies_Hz[0], 1.3);
}

TEST(DesignTarget, TableAmplitudesSelectRowsWithinTolerance) {
  nlohmann::json rows = {Row(1.0, 1e6, 1e5), Row(2.0, 1e6, 1e5), Row(1.0, 3e6, 2e5), Row(2.0, 3e6, 2e5)};
  rows[0]["amplitude_m"] = rows[1]["amplitude_m"] = 0.00095;  // a rig that undershoots 1 mm by 5 %
  rows[2]["amplitude_m"] = rows[3]["amplitude_m"] = 0.003;
  const DesignTarget t = ParseDesignTarget({{"table", rows}}, "design.target");
  const DesignTargetValues v = EvaluateTarget(t, {0.001, 0.003}, {1.0, 2.0}, {});
  ASSERT_EQ(v.k_storage_N_per_m.size(), 4u);
  EXPECT_EQ(v.k_storage_N_per_m[v.index(0, 1)], 1e6);
  EXPECT_EQ(v.k_storage_N_per_m[v.index(1, 0)], 3e6);
  EXPECT_EQ(testing::InputErrorMessage([&] { EvaluateTarget(t, {0.002}, {1.0, 2.0}, {}); }),
            "design.target.table: no target point within 15 % of design.amplitudes_m[0] = 0.002 m (target "
            "amplitudes: 0.00095, 0.003 m)");
}

TEST(DesignTarget, ParseErrorsNameTheKeyAndRule) {
  EXPECT_EQ(testing::InputErrorMessage([] { ParseDesignTarget({{"table", {Row(1, 1, 1)}}, {"maxwell", nlohmann::json::object()}},
                                           "design.target"); }),
            "design.target: must give exactly one of files, maxwell, table (got maxwell, table)");
  EXPECT_EQ(testing::InputErrorMessage([] { ParseDesignTarget(nlohmann::json::object(), "design.target"); }),
            "design.target: must give exactly one of files, maxwell, table (got none)");
  EXPECT_EQ(testing::InputErrorMessage([] { ParseDesignTarget({{"table", {Row(1, -1, 1)}}}, "design.target"); }),
            "design.target.table[0].k_storage_N_per_m = -1: must be > 0");
  EXPECT_EQ(testing::InputErrorMessage([] { ParseDesignTarget({{"table", {{{"frequency_Hz", 1}, {"c_eq_Ns_per_m", 1}}}}}, "design.target"); }),
            "design.target.table[0].k_storage_N_per_m: required key is missing");
  EXPECT_THAT(testing::InputErrorMessage([] { ParseDesignTarget({{"table", {Row(1, 1, 1)}}, {"colour", 1}}, "design.target"); }),
              HasSubstr("design.target.colour: unknown key"));
  nlohmann::json mixed = {Row(1, 1, 1), Row(2, 1, 1)};
  mixed[0]["amplitude_m"] = 0.001;
  EXPECT_EQ(testing::InputErrorMessage([&] { ParseDesignTarget({{"table", mixed}}, "design.target"); }),
            "design.target.table: give amplitude_m in every row or in none");
  EXPECT_EQ(testing::InputErrorMessage([] { ParseDesignTarget({{"maxwell", {{"series_stiffness_N_per_m", -1}}}}, "design.target"); }),
            "design.target.maxwell.series_stiffness_N_per_m = -1: must be > 0");
}

// Linear Maxwell element: K' = Ks w^2 t^2/(1 + w^2 t^2), C_eq = c/(1 + w^2 t^2), t = c/Ks (README "Physics
// and numerics", "Inter-car damper (Maxwell)").
TEST(DesignTarget, LinearMaxwellMatchesTheClosedForm) {
  const double ks = 8.82e6, c = 2452.5e3;
  const DesignTarget t = ParseDesignTarget(
      {{"maxwell", {{"law", "linear"}, {"series_stiffness_N_per_m", ks}, {"damping_Ns_per_m", c}}}}, "design.target");
  const auto band = LogSpacedFrequencies(0.5, 3.0, 3);
  const DesignTargetValues v = EvaluateTarget(t, {0.001}, band, {});
  ASSERT_TRUE(v.ok) << v.message;
  for (std::size_t i = 0; i < band.size(); ++i) {
    const double wt = 2.0 * M_PI * band[i] * c / ks;
    EXPECT_NEAR(v.k_storage_N_per_m[i], ks * wt * wt / (1 + wt * wt), kMaxwellRelTolerance * ks);
    const double c_eq = c / (1 + wt * wt);
    EXPECT_NEAR(v.c_eq_Ns_per_m[i], c_eq, kMaxwellRelTolerance * c_eq);
  }
}

// Lab-style CSVs of an elliptic loop F = K' x + C_eq xdot; the rig undershoots 1 mm by 3 %.
void WriteLoopCsv(const fs::path& file, double f, double amplitude_m, double k, double c) {
  std::ofstream out(file);
  out << "time [s],displacement [mm],force [kN]\n";
  const double rate = 200.0 * f, w = 2.0 * M_PI * f;
  const int n = static_cast<int>(6.0 * rate);
  for (int i = 0; i < n; ++i) {
    const double t = i / rate;
    const double x = amplitude_m * std::sin(w * t), v = amplitude_m * w * std::cos(w * t);
    char line[128];
    std::snprintf(line, sizeof line, "%.9g,%.12g,%.12g\n", t, x * 1e3, (k * x + c * v) * 1e-3);
    out << line;
  }
}

TEST(DesignTarget, MeasuredFilesGoThroughTheLoopPipelineAndMatchByAmplitude) {
  TempDir dir;
  WriteLoopCsv(dir.path() / "a_1Hz_1mm.csv", 1.0, 0.97e-3, 2e6, 1e5);
  WriteLoopCsv(dir.path() / "b_2Hz_1mm.csv", 2.0, 0.97e-3, 4e6, 5e4);
  WriteLoopCsv(dir.path() / "c_1Hz_3mm.csv", 1.0, 3e-3, 9e6, 9e4);  // another amplitude: not selected
  const DesignTarget t = ParseDesignTarget({{"files", {"*.csv"}}}, "design.target", dir.path());
  ASSERT_EQ(t.files.size(), 3u);
  ASSERT_EQ(t.points.size(), 3u);
  const DesignTargetValues v = EvaluateTarget(t, {0.001}, {1.0, std::sqrt(2.0), 2.0}, {});
  ASSERT_EQ(v.frequencies_Hz.size(), 3u);
  EXPECT_NEAR(v.k_storage_N_per_m[0], 2e6, 2e6 * kMeasuredRelTolerance);
  EXPECT_NEAR(v.k_storage_N_per_m[1], std::sqrt(8.0) * 1e6, 3e6 * kMeasuredRelTolerance);  // log-log midpoint
  EXPECT_NEAR(v.c_eq_Ns_per_m[2], 5e4, 5e4 * kMeasuredRelTolerance);
  EXPECT_THAT(testing::InputErrorMessage([&] { ParseDesignTarget({{"files", {"none*.csv"}}}, "design.target", dir.path()); }),
              HasSubstr("none*.csv"));
}

}  // namespace
}  // namespace pneushield
