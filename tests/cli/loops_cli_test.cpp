// The loops command as a user meets it: header files and a config with a column mapping; bad files
// give exit 1 with the file:line message and leave no output folder.
#include <gtest/gtest.h>

#include <cmath>

#include "cli/cli_support.hpp"
#include "pneushield/report/output.hpp"

namespace pneushield {
namespace {

using testing::RunCli;
using testing::TempDir;

// A lab-style record of a linear spring-damper: F = k x + c dx/dt, x = X sin(w t + phi).
std::string Record(double f, double x_mm, double k, double c, const std::string& header = "time [s],displacement [mm],force [kN]") {
  std::string text = header + "\n";
  char line[128];
  for (int i = 0; i < 4000; ++i) {
    const double t = i * 1e-3;
    const double w = 2 * M_PI * f;
    const double x = x_mm * 1e-3 * std::sin(w * t + 0.3);
    const double v = x_mm * 1e-3 * w * std::cos(w * t + 0.3);
    std::snprintf(line, sizeof line, "%.3f,%.6f,%.6f\n", t, x * 1e3, (k * x + c * v) * 1e-3);
    text += line;
  }
  return text;
}

TEST(LoopsCli, HeaderFilesGiveTheirMetrics) {
  TempDir dir;
  const auto file = dir.Write("spring_2Hz.csv", Record(2.0, 1.5, 2e6, 5e4));
  const auto out = dir.path() / "out";
  const auto r = RunCli({"loops", "--out", out.string(), file.string(), "--set", "output.plots=false"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const Table t = ReadCsvFile(out / "characteristics.csv");
  ASSERT_EQ(t.rows.size(), 1u);
  // K' = k and C_eq = c for a linear spring-damper; 0.2 % covers the 1e-6 logger resolution.
  EXPECT_NEAR(std::get<double>(t.rows[0][t.ColumnIndex("k_storage_N_per_m")]), 2e6, 2e-3 * 2e6);
  EXPECT_NEAR(std::get<double>(t.rows[0][t.ColumnIndex("c_eq_Ns_per_m")]), 5e4, 2e-3 * 5e4);
  EXPECT_EQ(std::get<std::string>(t.rows[0][t.ColumnIndex("source_file")]), "spring_2Hz.csv");
  for (const char* column : {"cycles_used", "sample_rate_Hz", "force_noise_N", "warnings"}) EXPECT_NO_THROW(t.ColumnIndex(column));
  EXPECT_TRUE(std::filesystem::exists(out / "provenance.json"));
}

TEST(LoopsCli, BadFileIsExitOneWithFileAndLineAndNoOutput) {
  TempDir dir;
  std::string text = Record(2.0, 1.5, 2e6, 5e4);
  const auto pos = text.find('\n', text.find('\n', text.find('\n') + 1) + 1);  // after line 3
  text.insert(pos + 1, "0.0031,1.0\n");                                        // line 4: ragged
  const auto good = dir.Write("good.csv", Record(1.0, 1.0, 1e6, 2e4));
  const auto bad = dir.Write("bad.csv", text);
  const auto out = dir.path() / "out";
  const auto r = RunCli({"loops", "--out", out.string(), good.string(), bad.string()});
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_EQ(r.err.rfind("error: " + bad.string() + ":4: ", 0), 0u) << r.err;
  EXPECT_FALSE(std::filesystem::exists(out));
}

TEST(LoopsCli, GlobMatchingNothingIsNamed) {
  TempDir dir;
  const auto config = dir.WriteJson("c.json", {{"kind", "loops"}, {"data", {{"files", {(dir.path() / "none*.csv").string()}}}}});
  const auto r = RunCli({"loops", "--config", config.string(), "--out", (dir.path() / "o").string()});
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.err.find("none*.csv"), std::string::npos) << r.err;
}

TEST(LoopsCli, ColumnMappingErrorsNameTheKey) {
  TempDir dir;
  const auto file = dir.Write("r.csv", Record(2.0, 1.5, 2e6, 5e4));
  const nlohmann::json config = {{"kind", "loops"},
                                 {"data", {{"files", {file.string()}},
                                           {"columns", {{{"column", 0}, {"quantity", "time"}, {"unit", "fortnight"}}}}}}};
  const auto path = dir.WriteJson("c.json", config);
  const auto r = RunCli({"loops", "--config", path.string(), "--out", (dir.path() / "o").string()});
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_EQ(r.err, "error: " + path.string() + ": data.columns[0].unit = \"fortnight\": unknown unit 'fortnight' for time (known: s, ms)\n");
}

}  // namespace
}  // namespace pneushield
