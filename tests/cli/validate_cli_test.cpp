// `pneushield validate` checks every config section the run would parse: the simulate section,
// each variant applied on the base config (its overrides and its `set`), the base sections under
// variants and the data section of fit. Each case: validate exits 1 with the run's message (naming
// key, value and rule) and the run itself refuses the config the same way, writing nothing.
#include <gtest/gtest.h>

#include <filesystem>

#include "cli/cli_support.hpp"
#include "pneushield/app/job_kinds.hpp"
#include "pneushield/report/output.hpp"

namespace pneushield {
namespace {

using testing::RunCli;
using testing::TempDir;

nlohmann::json Simulate() {
  return {{"kind", "simulate"},
          {"excitation", {{"frequencies_Hz", {1.0}}, {"amplitudes_m", {0.001}}}},
          {"output", {{"plots", false}}}};
}

nlohmann::json Characterize() {
  return {{"kind", "characterize"},
          {"excitation", {{"frequencies_Hz", {1.0}}, {"amplitudes_m", {0.002}}}},
          {"solver", {{"samples_per_period", 256}}},
          {"output", {{"plots", false}}}};
}

nlohmann::json Vehicle() {
  return {{"kind", "vehicle"},
          {"vehicle", {{"intercar", {{"element", "none"}}}}},
          {"analysis",
           {{"speeds_km_h", {300}},
            {"eigen", {{"enabled", false}}},
            {"frequency_domain", {{"enabled", true}, {"df_Hz", 0.05}}},
            {"time_domain", {{"enabled", false}}}}},
          {"output", {{"plots", false}}}};
}

// Its data globs are relative to the source folder, where these tests run the CLI.
nlohmann::json Fit() {
  return nlohmann::json::parse(testing::ReadText(std::filesystem::path(PNEUSHIELD_SOURCE_DIR) / "experiments/fit_intercar_damper.json"));
}

testing::CliResult RunInSource(const std::vector<std::string>& args, const TempDir& scratch) {
  static int counter = 0;
  return RunCli(args, PNEUSHIELD_SOURCE_DIR, scratch.path() / ("cli" + std::to_string(counter++)));
}

struct MissedCase {
  const char* name;
  nlohmann::json (*base)();
  const char* patch;    // JSON merge patch over the base config
  const char* message;  // after "error: <file>: "
};

void PrintTo(const MissedCase& c, std::ostream* os) { *os << c.name; }

class ValidateChecksWhatTheRunParses : public ::testing::TestWithParam<MissedCase> {};

TEST_P(ValidateChecksWhatTheRunParses, ExitOneNamingKeyValueAndRule) {
  TempDir dir;
  nlohmann::json c = GetParam().base();
  c.merge_patch(nlohmann::json::parse(GetParam().patch));
  const auto config = dir.WriteJson("c.json", c);
  const std::string message = GetParam().message;

  const auto v = RunInSource({"validate", config.string()}, dir);
  EXPECT_EQ(v.exit_code, 1) << v.Describe();
  EXPECT_EQ(v.err, "error: " + config.string() + ": " + message + "\n");
  EXPECT_EQ(v.out, "");

  // The run refuses it with the same message (module errors name the config file too), writing nothing.
  const auto out = dir.path() / "out";
  const auto r = RunInSource(
      {c["kind"].get<std::string>(), "--config", config.string(), "--out", out.string(), "--progress", "quiet"}, dir);
  EXPECT_EQ(r.exit_code, 1) << r.Describe();
  const std::string tail = ": " + message + "\n";
  EXPECT_TRUE(r.err == "error: " + message + "\n" ||
              (r.err.size() > tail.size() && r.err.compare(r.err.size() - tail.size(), tail.size(), tail) == 0))
      << r.err;
  EXPECT_FALSE(std::filesystem::exists(out));
}

INSTANTIATE_TEST_SUITE_P(
    Missed, ValidateChecksWhatTheRunParses,
    ::testing::Values(
        MissedCase{"simulate_measurement_cycles", &Simulate, R"({"simulate": {"measurement": {"cycles": 1}}})",
                   "simulate.measurement.cycles = 1: must lie in [2, 10000]"},
        MissedCase{"simulate_measurement_unknown_key", &Simulate, R"({"simulate": {"measurement": {"rate_Hz": 500}}})",
                   "simulate.measurement.rate_Hz: unknown key (valid here: enabled, sample_rate_Hz, cycles, "
                   "min_duration_s, force_noise_N, displacement_noise_m, force_drift_N_per_s, "
                   "displacement_drift_m_per_s, seed, displacement_unit, force_unit, file_prefix)"},
        MissedCase{"simulate_measurement_in_yaw", &Simulate,
                   R"({"windshield": {"subunit_count": 2, "subunit_lateral_positions_m": [-0.5, 0.5]},
                       "excitation": {"mode": "yaw", "amplitudes_m": null, "amplitudes_rad": [0.001]},
                       "simulate": {"measurement": {}}})",
                   "simulate.measurement: measurement records are written for longitudinal strokes only"},
        MissedCase{"characterize_variant_override", &Characterize,
                   R"({"variants": [{"label": "one"}, {"label": "two", "windshield": {"subunit_count": 0}}]})",
                   "variants[two]: windshield.subunit_count = 0: must be in [1, 1000]"},
        MissedCase{"characterize_variant_set", &Characterize,
                   R"({"variants": [{"label": "small", "set": {"windshield.subunit.aux_volume_m3": -0.001}}]})",
                   "variants[small]: windshield.subunit.aux_volume_m3 = -0.001: must be > 0"},
        MissedCase{"characterize_variant_set_kind", &Characterize,
                   R"({"variants": [{"label": "other", "set": {"kind": "simulate"}}]})",
                   "variants[other]: set.kind: not overridable in a variant"},
        MissedCase{"vehicle_base_under_variants", &Vehicle,
                   R"({"analysis": {"frequency_domain": {"df_Hz": -1}},
                       "variants": [{"label": "a", "set": {"analysis.frequency_domain.df_Hz": 0.05}}]})",
                   "analysis.frequency_domain.df_Hz = -1: must be > 0"},
        MissedCase{"fit_data_section", &Fit, R"({"data": {"force_sign": 2}})",
                   "data.force_sign = 2: must be 1 or -1"}),
    [](const auto& info) { return std::string(info.param.name); });

TEST(ValidateCli, VehicleVariantSetIsChecked) {
  TempDir dir;
  nlohmann::json c = Vehicle();
  c["variants"] = {{{"label", "a"}}, {{"label", "b"}, {"set", {{"analysis.frequency_domain.f_max_Hz", 0.05}}}}};
  const auto config = dir.WriteJson("c.json", c);
  const auto v = RunCli({"validate", config.string()});
  EXPECT_EQ(v.exit_code, 1) << v.Describe();
  EXPECT_EQ(v.err, "error: " + config.string() +
                       ": variants[1] (b): analysis.frequency_domain.f_max_Hz = 0.05: must exceed f_min_Hz\n");
}

TEST(ValidateCli, EveryShippedExperimentIsValid) {
  const std::filesystem::path source = PNEUSHIELD_SOURCE_DIR;
  TempDir dir;
  std::vector<std::filesystem::path> configs;
  for (const auto& entry : std::filesystem::directory_iterator(source / "experiments"))
    if (entry.path().extension() == ".json") configs.push_back(entry.path());
  // The dataset generators are simulate configs with a simulate.measurement section.
  for (const auto& entry : std::filesystem::recursive_directory_iterator(source / "datasets"))
    if (entry.path().filename() == "generate.json") configs.push_back(entry.path());
  for (const auto& config : configs) {
    const auto v = RunInSource({"validate", config.string()}, dir);
    EXPECT_EQ(v.exit_code, 0) << config << "\n" << v.Describe();
    EXPECT_NE(v.out.find(": valid "), std::string::npos) << v.out;
  }
  EXPECT_GE(configs.size(), 14u);
}

// The CLI's per-kind subcommands are the registry's: each kind has `pneushield <kind>` with its help
// line, and `validate` reaches each kind's validate function (its missing-section rule).
TEST(ValidateCli, EveryRegisteredKindIsASubcommand) {
  const auto help = RunCli({"--help"});
  EXPECT_EQ(help.exit_code, 0) << help.Describe();
  for (const auto& kind : JobKinds()) {
    EXPECT_NE(help.out.find(kind.name), std::string::npos) << kind.name;
    EXPECT_NE(help.out.find(kind.help), std::string::npos) << kind.name;
    const auto sub = RunCli({kind.name, "--help"});
    EXPECT_EQ(sub.exit_code, 0) << kind.name << "\n" << sub.Describe();
    for (const auto& flag : kind.flags) EXPECT_NE(sub.out.find(flag.name), std::string::npos) << kind.name;
    EXPECT_EQ(sub.out.find("--shard") != std::string::npos, kind.shardable) << kind.name;
  }
  TempDir dir;
  const std::pair<const char*, const char*> missing[] = {
      {"loops", "data: required for kind \"loops\" (data.files lists the CSV files)"},
      {"fit", "fit: required for kind \"fit\" (at least fit.free)"},
      {"design", "design: required section is missing for kind \"design\""}};
  for (const auto& [kind, message] : missing) {
    const auto config = dir.WriteJson(std::string(kind) + ".json", {{"kind", kind}});
    const auto v = RunCli({"validate", config.string()});
    EXPECT_EQ(v.exit_code, 1) << kind;
    EXPECT_EQ(v.err, "error: " + config.string() + ": " + message + "\n");
  }
}

// A variant's `set` entry is the same override as the section it names (characterize, like vehicle).
TEST(ValidateCli, CharacterizeVariantSetEqualsTheSectionOverride) {
  TempDir dir;
  nlohmann::json by_set = Characterize(), by_section = Characterize();
  by_set["variants"] = {{{"label", "one"}}, {{"label", "two"}, {"set", {{"windshield.subunit_count", 2}}}}};
  by_section["variants"] = {{{"label", "one"}}, {{"label", "two"}, {"windshield", {{"subunit_count", 2}}}}};
  const auto a = dir.path() / "a", b = dir.path() / "b";
  const auto ra = RunCli({"characterize", "-c", dir.WriteJson("a.json", by_set).string(), "--out", a.string()});
  const auto rb = RunCli({"characterize", "-c", dir.WriteJson("b.json", by_section).string(), "--out", b.string()});
  ASSERT_EQ(ra.exit_code, 0) << ra.Describe();
  ASSERT_EQ(rb.exit_code, 0) << rb.Describe();
  const Table t = ReadCsvFile(a / "comparison.csv");
  ASSERT_EQ(t.rows.size(), 2u);
  EXPECT_EQ(testing::ReadText(a / "comparison.csv"), testing::ReadText(b / "comparison.csv"));
  // Two subunits in parallel: twice the force of one at every condition, so the storage stiffness doubles.
  constexpr double kParallelTolerance = 1e-9;
  const double k_one = std::get<double>(t.rows[0][3]), k_two = std::get<double>(t.rows[1][3]);
  EXPECT_NEAR(k_two / k_one, 2.0, kParallelTolerance) << k_one << " " << k_two;
}

}  // namespace
}  // namespace pneushield
