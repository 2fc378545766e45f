// The characterize/simulate/validate/version commands as a user meets them: outputs and their
// columns, exit codes, exact messages for every config rule, no partial outputs on bad input.
#include <gtest/gtest.h>

#include "cli/cli_support.hpp"
#include "pneushield/report/output.hpp"

namespace pneushield {
namespace {

using testing::RunCli;
using testing::TempDir;

nlohmann::json SmallConfig() {
  return {{"kind", "characterize"},
          {"windshield", {{"subunit_count", 1}}},
          {"excitation", {{"frequencies_Hz", {0.5, 2.0}}, {"amplitudes_m", {0.001, 0.003}}}},
          {"solver", {{"samples_per_period", 512}}},
          {"output", {{"plots", false}, {"loops", true}}}};
}

TEST(CharacterizeCli, WritesTheContractOutputs) {
  TempDir dir;
  const auto config = dir.WriteJson("c.json", SmallConfig());
  const auto out = dir.path() / "out";
  const auto r = RunCli({"characterize", "--config", config.string(), "--out", out.string()});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  for (const char* name : {"characteristics.csv", "summary.json", "config.resolved.json", "provenance.json"})
    EXPECT_TRUE(std::filesystem::exists(out / name)) << name;
  const Table t = ReadCsvFile(out / "characteristics.csv");
  const std::vector<std::string> expected = {"frequency_Hz",       "amplitude_m",        "k_storage_N_per_m",
                                             "k_loss_N_per_m",     "loss_factor",        "c_eq_Ns_per_m",
                                             "energy_per_cycle_J", "k_extremes_N_per_m", "min_pressure_ratio",
                                             "periods_integrated"};
  EXPECT_EQ(t.columns, expected);
  EXPECT_EQ(t.rows.size(), 4u);
  const Table loop = ReadCsvFile(out / "loops/loop_2Hz_0.003m.csv");
  EXPECT_EQ(loop.columns, (std::vector<std::string>{"time_s", "displacement_m", "force_N", "pressure_a_Pa", "pressure_b_Pa"}));
  EXPECT_EQ(loop.rows.size(), 512u);
  // Leave nothing hidden behind (staging folders, temp files).
  for (const auto& entry : std::filesystem::directory_iterator(dir.path()))
    EXPECT_NE(entry.path().filename().string().front(), '.') << entry.path();
}

TEST(CharacterizeCli, ResolvedConfigReproducesTheTableExactly) {
  TempDir dir;
  const auto config = dir.WriteJson("c.json", SmallConfig());
  ASSERT_EQ(RunCli({"characterize", "--config", config.string(), "--out", (dir.path() / "a").string()}).exit_code, 0);
  const auto again = RunCli({"run", (dir.path() / "a" / "config.resolved.json").string(), "--out", (dir.path() / "b").string(), "--threads", "2"});
  ASSERT_EQ(again.exit_code, 0) << again.err;
  EXPECT_EQ(testing::ReadText(dir.path() / "a/characteristics.csv"), testing::ReadText(dir.path() / "b/characteristics.csv"));
}

TEST(CharacterizeCli, YawModeWritesRotationalUnits) {
  TempDir dir;
  nlohmann::json c = SmallConfig();
  c["windshield"] = {{"subunit_count", 4}, {"subunit_lateral_positions_m", {-0.5, -0.2, 0.2, 0.5}}};
  c["excitation"] = {{"mode", "yaw"}, {"frequencies_Hz", {1.0}}, {"amplitudes_rad", {0.002}}};
  const auto r = RunCli({"characterize", "--config", dir.WriteJson("c.json", c).string(), "--out", (dir.path() / "o").string()});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const Table t = ReadCsvFile(dir.path() / "o/characteristics.csv");
  EXPECT_EQ(t.columns[1], "amplitude_rad");
  EXPECT_EQ(t.columns[2], "k_storage_N_m_per_rad");
  EXPECT_EQ(t.columns[5], "c_eq_Nms_per_rad");
}

TEST(CharacterizeCli, SolverFailureIsExitTwoNamingTheCondition) {
  TempDir dir;
  nlohmann::json c = SmallConfig();
  c["windshield"]["subunit"] = {{"main_volume_m3", 0.05e-3}};  // a 3 mm stroke collapses this bellow
  const auto out = dir.path() / "o";
  const auto r = RunCli({"characterize", "--config", dir.WriteJson("c.json", c).string(), "--out", out.string()});
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_NE(r.err.find("not converged: 0.5 Hz, amplitude 0.003"), std::string::npos) << r.err;
  EXPECT_TRUE(std::filesystem::exists(out / "summary.json"));
  const auto summary = nlohmann::json::parse(testing::ReadText(out / "summary.json"));
  EXPECT_EQ(summary["status"], "not_converged");
}

TEST(CharacterizeCli, MissingGnuplotIsAWarningNotAFailure) {
  TempDir dir;
  nlohmann::json c = SmallConfig();
  c["output"]["plots"] = true;
  const auto r = RunCli({"characterize", "--config", dir.WriteJson("c.json", c).string(), "--out", (dir.path() / "o").string()},
                        {"PNEUSHIELD_GNUPLOT=/nonexistent/gnuplot"});
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.err.find("warning: gnuplot not found"), std::string::npos) << r.err;
  const auto summary = nlohmann::json::parse(testing::ReadText(dir.path() / "o/summary.json"));
  EXPECT_FALSE(summary["warnings"].empty());
}

TEST(Cli, VersionAndValidate) {
  const auto v = RunCli({"version"});
  EXPECT_EQ(v.exit_code, 0);
  EXPECT_EQ(v.out.rfind("pneushield ", 0), 0u) << v.out;
  TempDir dir;
  const auto r = RunCli({"validate", dir.WriteJson("c.json", SmallConfig()).string()});
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("valid characterize experiment"), std::string::npos) << r.out;
}

struct RuleCase {
  const char* name;
  const char* patch;        // JSON merge patch over SmallConfig()
  const char* message;      // expected error message after "error: <file>: "
};

class ConfigRules : public ::testing::TestWithParam<RuleCase> {};

TEST_P(ConfigRules, BadInputIsExitOneWithTheExactMessageAndNoOutput) {
  TempDir dir;
  nlohmann::json c = SmallConfig();
  c.merge_patch(nlohmann::json::parse(GetParam().patch));
  const auto config = dir.WriteJson("c.json", c);
  const auto out = dir.path() / "out";
  const auto r = RunCli({"characterize", "--config", config.string(), "--out", out.string()});
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_EQ(r.err, "error: " + config.string() + ": " + GetParam().message + "\n");
  EXPECT_FALSE(std::filesystem::exists(out));
}

INSTANTIATE_TEST_SUITE_P(
    Rules, ConfigRules,
    ::testing::Values(
        RuleCase{"unknown_key", R"({"windshield": {"subunit": {"volume": 1}}})",
                 "windshield.subunit.volume: unknown key (valid here: main_volume_m3, aux_volume_m3, effective_area_m2, "
                 "effective_area_slope_m, orifice_diameter_m, discharge_coefficient, polytropic_exponent, "
                 "charge_gauge_pressure_Pa, laminar_pressure_ratio, refill_time_constant_s)"},
        RuleCase{"unknown_top_key", R"({"solvr": {}})",
                 "solvr: unknown key (valid here: kind, name, description, model, windshield, damper, excitation, "
                 "solver, output, variants, data, fit, design, explore, simulate, vehicle, analysis, contact, uncertainty)"},
        RuleCase{"wrong_type", R"({"windshield": {"subunit": {"main_volume_m3": "big"}}})",
                 "windshield.subunit.main_volume_m3 = \"big\": must be a number, got string"},
        RuleCase{"negative_volume", R"({"windshield": {"subunit": {"aux_volume_m3": -0.001}}})",
                 "windshield.subunit.aux_volume_m3 = -0.001: must be > 0"},
        RuleCase{"zero_area", R"({"windshield": {"subunit": {"effective_area_m2": 0}}})",
                 "windshield.subunit.effective_area_m2 = 0: must be > 0"},
        RuleCase{"zero_diameter", R"({"windshield": {"subunit": {"orifice_diameter_m": 0}}})",
                 "windshield.subunit.orifice_diameter_m = 0: must be > 0"},
        RuleCase{"laminar_ratio_high", R"({"windshield": {"subunit": {"laminar_pressure_ratio": 1.0}}})",
                 "windshield.subunit.laminar_pressure_ratio = 1: must lie in (r_c, 1) = (0.52828, 1)"},
        RuleCase{"laminar_ratio_low", R"({"windshield": {"subunit": {"laminar_pressure_ratio": 0.5}}})",
                 "windshield.subunit.laminar_pressure_ratio = 0.5: must lie in (r_c, 1) = (0.52828, 1)"},
        RuleCase{"discharge_coefficient", R"({"windshield": {"subunit": {"discharge_coefficient": 1.5}}})",
                 "windshield.subunit.discharge_coefficient = 1.5: must be in (0, 1]"},
        RuleCase{"empty_frequencies", R"({"excitation": {"frequencies_Hz": []}})",
                 "excitation.frequencies_Hz = []: must list at least one frequency for kind \"characterize\""},
        RuleCase{"negative_frequency", R"({"excitation": {"frequencies_Hz": [1, -2]}})",
                 "excitation.frequencies_Hz[1] = -2: must be > 0"},
        RuleCase{"empty_amplitudes", R"({"excitation": {"amplitudes_m": []}})",
                 "excitation.amplitudes_m = []: must list at least one amplitude for kind \"characterize\""},
        RuleCase{"unknown_mode", R"({"excitation": {"mode": "roll"}})",
                 "excitation.mode = \"roll\": unknown mode (valid: longitudinal, yaw)"},
        RuleCase{"yaw_without_positions", R"({"excitation": {"mode": "yaw", "amplitudes_m": null, "amplitudes_rad": [0.001]}})",
                 "windshield.subunit_lateral_positions_m: yaw mode needs one position per subunit (1), got 0"},
        RuleCase{"yaw_with_metres", R"({"excitation": {"mode": "yaw"}})",
                 "excitation.amplitudes_m = [0.001,0.003]: yaw mode takes rotation amplitudes: use excitation.amplitudes_rad"},
        RuleCase{"subunit_count", R"({"windshield": {"subunit_count": 0}})",
                 "windshield.subunit_count = 0: must be in [1, 1000]"},
        RuleCase{"count_not_integer", R"({"windshield": {"subunit_count": 2.5}})",
                 "windshield.subunit_count = 2.5: must be an integer"},
        RuleCase{"rtol", R"({"solver": {"rtol": 0}})", "solver.rtol = 0: must be in (0, 0.01)"},
        RuleCase{"method", R"({"solver": {"method": "newton"}})",
                 "solver.method = \"newton\": unknown method (valid: shooting, cycling)"},
        RuleCase{"integrator", R"({"solver": {"integrator": "rk4"}})",
                 "solver.integrator = \"rk4\": unknown integrator (valid: explicit, bdf)"},
        RuleCase{"samples", R"({"solver": {"samples_per_period": 30}})",
                 "solver.samples_per_period = 30: must be a multiple of 4 and >= 16"},
        RuleCase{"unknown_kind", R"({"kind": "optimise"})",
                 "kind = \"optimise\": unknown kind (valid: simulate, characterize, loops, fit, design, explore, vehicle, contact, uncertainty)"},
        RuleCase{"model", R"({"model": "hydraulic"})",
                 "model = \"hydraulic\": unknown model family (valid: windshield, maxwell)"},
        RuleCase{"damper_law", R"({"damper": {"law": "quadratic"}})",
                 "damper.law = \"quadratic\": unknown damper law (valid: linear, bilinear, table)"},
        RuleCase{"damper_stiffness", R"({"damper": {"series_stiffness_N_per_m": -1}})",
                 "damper.series_stiffness_N_per_m = -1: must be > 0"},
        RuleCase{"ambient", R"({"windshield": {"ambient": {"temperature_K": 0}}})",
                 "windshield.ambient.temperature_K = 0: must be > 0"}),
    [](const auto& info) { return std::string(info.param.name); });

TEST(ConfigRules, JsonSyntaxErrorNamesLineAndColumn) {
  TempDir dir;
  const auto config = dir.Write("c.json", "{\n  \"kind\": \"characterize\",\n  \"excitation\": {,}\n}\n");
  const auto r = RunCli({"characterize", "--config", config.string(), "--out", (dir.path() / "o").string()});
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_EQ(r.err.rfind("error: " + config.string() + ":3:18: invalid JSON", 0), 0u) << r.err;
}

TEST(ConfigRules, SetOverridesAreCheckedLikeTheFile) {
  TempDir dir;
  const auto config = dir.WriteJson("c.json", SmallConfig());
  const auto r = RunCli({"characterize", "--config", config.string(), "--out", (dir.path() / "o").string(), "--set",
                         "windshield.subunit.polytropic_exponent=2"});
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_EQ(r.err, "error: " + config.string() +
                       ": windshield.subunit.polytropic_exponent = 2: must be in [1, 1.67] (1 isothermal, 1.4 adiabatic air)\n");
}

}  // namespace
}  // namespace pneushield
