// Variant grids through the CLI: `validate` lists the expanded variants, a grid run writes one folder
// per variant and `reproduce` of it gives the same outputs, and a bad grid exits 1 naming the file and
// the key, writing nothing.
#include <gtest/gtest.h>

#include <filesystem>
#include <set>
#include <string>

#include "cli_support.hpp"
#include "pneushield/report/output.hpp"

namespace pneushield {
namespace {

using testing::RunCli;
using testing::TempDir;

// A small vehicle run (frequency domain only, coarse grid: about a second) with a 2 x 2 grid, keys
// written out of alphabetical order.
std::string GridConfigText(const std::string& grid_key = "vehicle.secondary.yaw_damper.law") {
  return R"({
  "kind": "vehicle",
  "name": "grid",
  "analysis": {"speeds_km_h": [300], "eigen": {"enabled": false},
               "frequency_domain": {"enabled": true, "df_Hz": 0.05}, "time_domain": {"enabled": false}},
  "output": {"plots": false},
  "variants": {
    "grid": {")" + grid_key + R"(": ["linear", "bilinear"],
             "vehicle.intercar.element": ["none", "windshield"]},
    "label": "{vehicle.intercar.element} {)" + grid_key + R"(}"
  }
})";
}

TEST(VariantGridCli, ValidateListsTheExpandedVariants) {
  TempDir dir;
  const auto file = dir.Write("grid.json", GridConfigText());
  const auto r = RunCli({"validate", file.string()});
  ASSERT_EQ(r.exit_code, 0) << r.Describe();
  EXPECT_EQ(r.out, file.string() + ": valid vehicle experiment 'grid' (windshield model)\n"
                   "  4 variants:\n"
                   "    none linear: vehicle.secondary.yaw_damper.law=\"linear\", vehicle.intercar.element=\"none\"\n"
                   "    windshield linear: vehicle.secondary.yaw_damper.law=\"linear\", vehicle.intercar.element=\"windshield\"\n"
                   "    none bilinear: vehicle.secondary.yaw_damper.law=\"bilinear\", vehicle.intercar.element=\"none\"\n"
                   "    windshield bilinear: vehicle.secondary.yaw_damper.law=\"bilinear\", vehicle.intercar.element=\"windshield\"\n");
}

TEST(VariantGridCli, ValidateListsListedVariantsWithTheirOverrides) {
  TempDir dir;
  const auto file = dir.Write("list.json", R"({"kind": "vehicle",
      "variants": [{"label": "TW", "set": {"vehicle.intercar.element": "none"}},
                   {"label": "fast", "analysis": {"speeds_km_h": [350]}}]})");
  const auto r = RunCli({"validate", file.string()});
  ASSERT_EQ(r.exit_code, 0) << r.Describe();
  EXPECT_NE(r.out.find("\n  2 variants:\n    TW: vehicle.intercar.element=\"none\"\n"
                       "    fast: analysis={\"speeds_km_h\":[350]}\n"),
            std::string::npos)
      << r.out;
}

TEST(VariantGridCli, RunWritesEachVariantAndReproduceMatches) {
  TempDir dir;
  const auto file = dir.Write("grid.json", GridConfigText());
  const auto out = dir.path() / "run";
  const auto r = RunCli({"run", file.string(), "--out", out.string()});
  ASSERT_EQ(r.exit_code, 0) << r.Describe();
  for (const char* folder : {"none-linear", "windshield-linear", "none-bilinear", "windshield-bilinear"})
    EXPECT_TRUE(std::filesystem::exists(out / folder / "sperling.csv")) << folder;
  const Table comparison = ReadCsvFile(out / "comparison.csv");
  std::set<std::string> labels;
  for (const auto& row : comparison.rows) labels.insert(std::get<std::string>(row[comparison.ColumnIndex("variant")]));
  EXPECT_EQ(labels, (std::set<std::string>{"none linear", "windshield linear", "none bilinear", "windshield bilinear"}));
  // The resolved config holds the expanded list: re-running it gives the same tables.
  const auto resolved = nlohmann::json::parse(testing::ReadText(out / "config.resolved.json"));
  ASSERT_TRUE(resolved["variants"].is_array());
  EXPECT_EQ(resolved["variants"][1],
            (nlohmann::json{{"label", "windshield linear"},
                            {"set", {{"vehicle.intercar.element", "windshield"}, {"vehicle.secondary.yaw_damper.law", "linear"}}}}));
  const auto again = RunCli({"reproduce", out.string(), "--out", (dir.path() / "again").string()});
  EXPECT_EQ(again.exit_code, 0) << again.Describe();
  EXPECT_NE(again.out.find("equal"), std::string::npos) << again.out;
}

TEST(VariantGridCli, AnUnknownGridKeyExitsOneNamingFileAndKeyAndWritesNothing) {
  TempDir dir;
  const auto file = dir.Write("bad.json", GridConfigText("vehicle.secondary.yaw_damper.lw"));
  const std::string expected = "error: " + file.string() +
                               ": variants.grid.vehicle.secondary.yaw_damper.lw: unknown key of section "
                               "vehicle.secondary.yaw_damper (valid here: ";
  const auto v = RunCli({"validate", file.string()});
  EXPECT_EQ(v.exit_code, 1) << v.Describe();
  EXPECT_EQ(v.err.rfind(expected, 0), 0u) << v.err;
  const auto out = dir.path() / "run";
  const auto r = RunCli({"run", file.string(), "--out", out.string()});
  EXPECT_EQ(r.exit_code, 1) << r.Describe();
  EXPECT_EQ(r.err.rfind(expected, 0), 0u) << r.err;
  EXPECT_FALSE(std::filesystem::exists(out));
}

TEST(VariantGridCli, AnEmptyValueListOrAStrayPlaceholderExitsOne) {
  TempDir dir;
  std::string empty = GridConfigText();
  empty.replace(empty.find("[\"none\", \"windshield\"]"), std::string("[\"none\", \"windshield\"]").size(), "[]");
  const auto e = RunCli({"validate", dir.Write("empty.json", empty).string()});
  EXPECT_EQ(e.exit_code, 1) << e.Describe();
  EXPECT_NE(e.err.find("empty.json: variants.grid.vehicle.intercar.element = []: must list at least one value"),
            std::string::npos)
      << e.err;
  std::string stray = GridConfigText();
  stray.replace(stray.find("{vehicle.intercar.element}"), std::string("{vehicle.intercar.element}").size(), "{vehicle.foo}");
  const auto s = RunCli({"validate", dir.Write("stray.json", stray).string()});
  EXPECT_EQ(s.exit_code, 1) << s.Describe();
  EXPECT_NE(s.err.find("stray.json: variants.label: placeholder {vehicle.foo} names no grid key (grid keys: "
                       "vehicle.secondary.yaw_damper.law, vehicle.intercar.element)"),
            std::string::npos)
      << s.err;
}

}  // namespace
}  // namespace pneushield
