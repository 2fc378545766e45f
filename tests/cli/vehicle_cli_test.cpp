// The `vehicle` job through the CLI: contract outputs, thread-count independence, bad input (exit 1,
// nothing written) and a diverging time-domain run (exit 2 naming the condition).
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <map>

#include "cli_support.hpp"
#include "pneushield/report/output.hpp"

namespace pneushield {
namespace {

using testing::RunCli;
using testing::TempDir;

// One speed, short time domain, a coarse frequency grid: seconds, not minutes.
nlohmann::json SmallConfig() {
  return {{"kind", "vehicle"},
          {"name", "small"},
          {"vehicle", {{"intercar", {{"element", "none"}}}}},
          {"analysis",
           {{"speeds_km_h", {300}},
            {"eigen", {{"enabled", false}}},
            {"frequency_domain", {{"enabled", true}, {"df_Hz", 0.05}}},
            {"time_domain", {{"enabled", true}, {"duration_s", 5}, {"warmup_s", 1}, {"sample_rate_Hz", 100}}}}},
          {"output", {{"plots", false}}}};
}

TEST(VehicleCli, WritesTheContractTablesAndIsIdenticalOnOneAndTwoThreads) {
  TempDir dir;
  nlohmann::json c = SmallConfig();
  c["variants"] = {{{"label", "TW"}, {"set", {{"vehicle.intercar.element", "none"}}}},
                   {{"label", "ID"}, {"set", {{"vehicle.intercar.element", "dampers"}}}}};
  const auto file = dir.WriteJson("c.json", c);
  const auto r1 = RunCli({"vehicle", "--config", file.string(), "--out", (dir.path() / "a").string(), "--threads", "1"});
  ASSERT_EQ(r1.exit_code, 0) << r1.err;
  const auto r2 = RunCli({"vehicle", "--config", file.string(), "--out", (dir.path() / "b").string(), "--threads", "2"});
  ASSERT_EQ(r2.exit_code, 0) << r2.err;
  for (const char* name : {"tw/sperling.csv", "tw/rms.csv", "id/sperling.csv", "id/rms.csv", "comparison.csv",
                           "tw/time_history_300kmh.csv"})
    EXPECT_EQ(testing::ReadText(dir.path() / "a" / name), testing::ReadText(dir.path() / "b" / name)) << name;
  const Table s = ReadCsvFile(dir.path() / "a/tw/sperling.csv");
  EXPECT_EQ(s.columns, (std::vector<std::string>{"speed_km_h", "car", "position", "direction", "method", "W"}));
  // 3 cars x 3 positions x 2 directions x 3 methods.
  EXPECT_EQ(s.rows.size(), 54u);
  const Table rms = ReadCsvFile(dir.path() / "a/tw/rms.csv");
  EXPECT_EQ(rms.columns, (std::vector<std::string>{"speed_km_h", "car", "quantity", "method", "value"}));
  EXPECT_EQ(rms.rows.size(), 36u);  // 3 cars x 6 quantities x 2 methods
  const auto summary = nlohmann::json::parse(testing::ReadText(dir.path() / "a/summary.json"));
  EXPECT_EQ(summary["status"], "ok");
}

// comparison.csv's car-body mode is the least-damped lateral mode of eigen.csv in 0.5-3 Hz, and its
// Sperling band the peak of B(f)^2 G(f) over psd.csv, with B written out here (spectral Sperling weighting).
TEST(VehicleCli, ComparisonNamesTheCarbodyModeAndTheSperlingBand) {
  TempDir dir;
  nlohmann::json c = SmallConfig();
  c["analysis"]["eigen"] = {{"enabled", true}, {"critical_speed_max_km_h", 100}};
  c["analysis"]["time_domain"]["enabled"] = false;
  c["variants"] = {{{"label", "TW"}, {"set", {{"vehicle.contact.conicity", 0.05}}}}};
  const auto file = dir.WriteJson("c.json", c);
  const auto r = RunCli({"vehicle", "--config", file.string(), "--out", (dir.path() / "a").string()});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto number = [](const TableCell& cell) { return std::get<double>(cell); };
  const Table eigen = ReadCsvFile(dir.path() / "a/tw/eigen.csv");
  double zeta = 1e300, f = NAN;
  for (const auto& row : eigen.rows) {
    const double fr = number(row[eigen.ColumnIndex("f_Hz")]), z = number(row[eigen.ColumnIndex("zeta")]);
    if (fr >= 0.5 && fr <= 3.0 && number(row[eigen.ColumnIndex("lateral_share")]) >= 0.5 && z < zeta) {
      zeta = z;
      f = fr;
    }
  }
  ASSERT_LT(zeta, 1.0) << "no lateral car-body mode in 0.5-3 Hz";
  const Table psd = ReadCsvFile(dir.path() / "a/tw/psd.csv");
  double peak = -1, peak_f = NAN;
  for (const auto& row : psd.rows) {
    if (std::get<std::string>(row[psd.ColumnIndex("channel")]) != "M2.floor_centre.ay" ||
        std::get<std::string>(row[psd.ColumnIndex("method")]) != "frequency_domain")
      continue;
    const double fr = number(row[psd.ColumnIndex("f_Hz")]);
    if (fr < 0.5 || fr > 40) continue;
    const double bs = 0.588 * std::sqrt((1.911 * fr * fr + std::pow(0.25 * fr * fr, 2)) /
                                        (std::pow(1 - 0.2777 * fr * fr, 2) + std::pow(1.563 * fr - 0.0368 * fr * fr * fr, 2)));
    const double integrand = std::pow(1.25 * bs, 2) * number(row[psd.ColumnIndex("psd")]);
    if (integrand > peak) {
      peak = integrand;
      peak_f = fr;
    }
  }
  ASSERT_GT(peak, 0.0);
  const Table cmp = ReadCsvFile(dir.path() / "a/comparison.csv");
  int checked = 0;
  for (const auto& row : cmp.rows) {
    EXPECT_DOUBLE_EQ(number(row[cmp.ColumnIndex("carbody_mode_zeta")]), zeta);
    EXPECT_DOUBLE_EQ(number(row[cmp.ColumnIndex("carbody_mode_f_Hz")]), f);
    if (std::get<std::string>(row[cmp.ColumnIndex("car")]) == "M2" &&
        std::get<std::string>(row[cmp.ColumnIndex("direction")]) == "lateral") {
      EXPECT_DOUBLE_EQ(number(row[cmp.ColumnIndex("sperling_peak_f_Hz_frequency_domain")]), peak_f);
      EXPECT_EQ(std::get<std::string>(row[cmp.ColumnIndex("sperling_peak_f_Hz_time_domain")]), "");  // no time domain
      ++checked;
    }
  }
  EXPECT_EQ(checked, 1);
}

// The describing function at a stroke far inside the laminar band is the small-signal law (README "The default
// train"), so the frequency-domain ride must agree with the default small-signal run; at 1 mm the subunits
// are several times stiffer in band and the longitudinal vibration must change.
TEST(VehicleCli, DescribingFunctionTendsToTheSmallSignalWindshield) {
  TempDir dir;
  nlohmann::json c = SmallConfig();
  c["vehicle"]["intercar"]["element"] = "windshield";
  c["analysis"]["time_domain"]["enabled"] = false;
  c["analysis"]["frequency_domain"]["f_max_Hz"] = 20.0;
  auto run = [&](const char* label, const nlohmann::json& amplitude) {
    nlohmann::json v = c;
    v["analysis"]["frequency_domain"]["windshield_amplitude_m"] = amplitude;
    const auto out = dir.path() / label;
    const auto r = RunCli({"vehicle", "--config", dir.WriteJson(std::string(label) + ".json", v).string(), "--out",
                           out.string()});
    EXPECT_EQ(r.exit_code, 0) << r.err;
    std::map<std::string, double> values;
    const Table rms = ReadCsvFile(out / "rms.csv");
    for (const auto& row : rms.rows)
      if (std::get<std::string>(row[rms.ColumnIndex("method")]) == "frequency_domain")
        values[std::get<std::string>(row[rms.ColumnIndex("car")]) + "." +
               std::get<std::string>(row[rms.ColumnIndex("quantity")])] =
            std::get<double>(row[rms.ColumnIndex("value")]);
    return values;
  };
  const auto small_signal = run("ss", nullptr);
  const auto micro = run("um", 1e-6);
  const auto millimetre = run("mm", 1e-3);
  ASSERT_EQ(small_signal.size(), 18u);
  // 1 um: the describing function equals the Zener law to ~1e-4 (its grid interpolation); RMS follows.
  constexpr double kSmallStrokeTolerance = 2e-3;
  for (const auto& [key, value] : small_signal) EXPECT_NEAR(micro.at(key), value, kSmallStrokeTolerance * value) << key;
  EXPECT_GT(std::abs(millimetre.at("M2.ax") - small_signal.at("M2.ax")), 0.05 * small_signal.at("M2.ax"));
}

struct BadCase {
  const char* name;
  const char* assignment;
  const char* message;
};

class VehicleConfigRules : public ::testing::TestWithParam<BadCase> {};

TEST_P(VehicleConfigRules, BadInputIsExitOneNamingTheKeyAndWritesNothing) {
  TempDir dir;
  const auto out = dir.path() / "o";
  const auto r = RunCli({"vehicle", "--config", dir.WriteJson("c.json", SmallConfig()).string(), "--out", out.string(),
                         "--set", GetParam().assignment});
  EXPECT_EQ(r.exit_code, 1) << r.err;
  EXPECT_NE(r.err.find(GetParam().message), std::string::npos) << r.err;
  EXPECT_FALSE(std::filesystem::exists(out));
}

INSTANTIATE_TEST_SUITE_P(
    Vehicle, VehicleConfigRules,
    ::testing::Values(BadCase{"NegativeMass", "vehicle.carbody.mass_kg=-1", "vehicle.carbody.mass_kg"},
                      BadCase{"UnknownElement", "vehicle.intercar.element=\"magic\"", "vehicle.intercar.element"},
                      BadCase{"UnknownVehicleKey", "vehicle.carbody.colour=1", "vehicle.carbody.colour"},
                      BadCase{"UnknownAnalysisKey", "analysis.time_domain.durations_s=5", "analysis.time_domain.durations_s"},
                      BadCase{"ShortDuration", "analysis.time_domain.duration_s=2", "analysis.time_domain.duration_s"},
                      BadCase{"NoSpeeds", "analysis.speeds_km_h=[]", "analysis.speeds_km_h"}),
    [](const ::testing::TestParamInfo<BadCase>& info) { return info.param.name; });

TEST(VehicleCli, DivergingTimeDomainRunIsExitTwoNamingTheCondition) {
  TempDir dir;
  nlohmann::json c = SmallConfig();
  // Far beyond the critical speed: high conicity, no yaw dampers to speak of, 600 km/h.
  c["analysis"]["speeds_km_h"] = {600};
  c["analysis"]["frequency_domain"]["enabled"] = false;
  c["analysis"]["time_domain"]["duration_s"] = 20;
  c["vehicle"]["contact"] = {{"conicity", 0.4}};
  c["vehicle"]["secondary"] = {{"yaw_damper", {{"c_N_s_per_m", 1000.0}}}};
  const auto out = dir.path() / "o";
  const auto r = RunCli({"vehicle", "--config", dir.WriteJson("c.json", c).string(), "--out", out.string()});
  EXPECT_EQ(r.exit_code, 2) << r.err;
  // The wheelsets leave the track (5 cm) well before a car body reaches 1 m.
  EXPECT_NE(r.err.find("wheelset lateral displacement relative to the track exceeded 0.05 m at t = "), std::string::npos)
      << r.err;
  EXPECT_NE(r.err.find("hunting"), std::string::npos) << r.err;
  const auto summary = nlohmann::json::parse(testing::ReadText(out / "summary.json"));
  EXPECT_EQ(summary["status"], "not_converged");
  ASSERT_EQ(summary["failures"].size(), 1u);
}

}  // namespace
}  // namespace pneushield
