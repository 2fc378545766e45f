#include "pneushield/explore/run_comparison.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "cli/cli_support.hpp"

namespace pneushield {
namespace {

using testing::ScratchDir;
using testing::WriteText;
namespace fs = std::filesystem;

Table Sample() {
  Table t;
  t.columns = {"index", "k", "status"};
  t.AddRow({0.0, 1.5, std::string("ok")});
  t.AddRow({1.0, std::numeric_limits<double>::quiet_NaN(), std::string("not_converged")});
  return t;
}

TEST(CompareTables, EqualTablesIncludingNaNHaveNoDifferences) {
  EXPECT_TRUE(CompareTables(Sample(), Sample(), 10).empty());
}

TEST(CompareTables, EveryDifferingCellIsNamedByRowIndexAndColumn) {
  Table b = Sample();
  b.rows[0][1] = std::nextafter(1.5, 2.0);  // one ulp: still a difference
  b.rows[1][2] = std::string("ok");
  const auto d = CompareTables(Sample(), b, 10);
  ASSERT_EQ(d.size(), 2u);
  EXPECT_EQ(d[0], "row 1 (index 0), column k: 1.5 vs 1.5000000000000002");
  EXPECT_EQ(d[1], "row 2 (index 1), column status: \"not_converged\" vs \"ok\"");
  Table c = Sample();
  c.rows.pop_back();
  EXPECT_EQ(CompareTables(Sample(), c, 10), std::vector<std::string>{"2 rows vs 1"});
  std::size_t unlisted = 0;
  EXPECT_EQ(CompareTables(Sample(), b, 1, &unlisted).size(), 1u);
  EXPECT_EQ(unlisted, 1u);
}

TEST(CompareJson, SkipsExecutionFactsAndComparesTheRestExactly) {
  const nlohmann::json a = {{"best", {{"index", 3}, {"c_eq", 1.25}}}, {"execution", {{"seconds", 1.0}}},
                            {"wall_time_s", 2.0}, {"search_wall_time_s", 3.0}, {"list", {1, 2}}};
  nlohmann::json b = a;
  b["execution"]["seconds"] = 7.0;
  b["wall_time_s"] = 9.0;
  b["search_wall_time_s"] = 4.0;
  RunComparisonOptions options;
  EXPECT_TRUE(CompareJson(a, b, options).empty());
  b["best"]["c_eq"] = 1.2500000000000002;
  b["list"].push_back(3);
  b["extra"] = true;
  const auto d = CompareJson(a, b, options);
  ASSERT_EQ(d.size(), 3u);
  EXPECT_EQ(d[0], "best.c_eq: 1.25 vs 1.2500000000000002");
  EXPECT_EQ(d[1], "extra: only in the reproduction");
  EXPECT_EQ(d[2], "list: 2 elements vs 3");
  options.json_relative_tolerance = 1e-12;
  b = a;
  b["best"]["c_eq"] = 1.2500000000000002;
  EXPECT_TRUE(CompareJson(a, b, options).empty());
}

TEST(CompareTextLines, NamesTheLineAndShowsTheDifferenceInContext) {
  const std::string a = "<html>\n<tr><td>M2</td><td>2.345</td></tr>\n</html>\n";
  EXPECT_TRUE(CompareTextLines(a, a, 10).empty());
  std::string b = a;
  b.replace(b.find("2.345"), 5, "2.346");
  EXPECT_EQ(CompareTextLines(a, b, 10),
            std::vector<std::string>{"line 2: \"<tr><td>M2</td><td>2.345</td></tr>\" vs \"<tr><td>M2</td><td>2.346</td></tr>\""});
  const std::string long_line = std::string(100, 'x') + "1" + std::string(100, 'y');
  std::string changed = long_line;
  changed[100] = '2';
  EXPECT_EQ(CompareTextLines(long_line, changed, 10),
            std::vector<std::string>{"line 1: \"..." + std::string(40, 'x') + "1" + std::string(39, 'y') + "...\" vs \"..." +
                                     std::string(40, 'x') + "2" + std::string(39, 'y') + "...\""});
  EXPECT_EQ(CompareTextLines(a, a + "more\n", 10), std::vector<std::string>{"3 lines vs 4"});
  std::size_t unlisted = 0;
  EXPECT_EQ(CompareTextLines("1\n2\n3\n", "4\n5\n6\n", 1, &unlisted).size(), 1u);
  EXPECT_EQ(unlisted, 2u);
}

TEST(CompareRunFolders, ComparesReportPagesExactly) {
  ScratchDir dir;
  for (const char* run : {"a", "b"}) {
    fs::create_directories(dir / run);
    WriteText(dir / run / "report.html", "<p>1.25</p>\n");
  }
  EXPECT_TRUE(CompareRunFolders(dir / "a", dir / "b").equal());
  WriteText(dir / "b" / "report.html", "<p>1.26</p>\n");
  const RunComparison c = CompareRunFolders(dir / "a", dir / "b");
  EXPECT_FALSE(c.equal());
  EXPECT_NE(c.Report().find("report.html: line 1: \"<p>1.25</p>\" vs \"<p>1.26</p>\""), std::string::npos) << c.Report();
}

TEST(CompareRunFolders, ReportsMissingAndExtraOutputsAndIgnoresThePlotsAndJournal) {
  ScratchDir dir;
  for (const char* run : {"a", "b"}) {
    fs::create_directories(dir / run / "plots");
    WriteText(dir / run / "results.csv", FormatCsv(Sample()));
    WriteText(dir / run / "summary.json", std::string("{\"out\": \"") + (dir / run).string() + "/x.csv\"}");
    WriteText(dir / run / "plots" / "p.svg", run);  // differs, not compared
    WriteText(dir / run / "journal.csv", run);      // line order follows the thread schedule
  }
  RunComparison c = CompareRunFolders(dir / "a", dir / "b");
  EXPECT_TRUE(c.equal()) << c.Report();  // the folder's own path compares equal
  EXPECT_EQ(c.not_compared, std::vector<std::string>{"plots/p.svg"});
  WriteText(dir / "a" / "pareto.csv", FormatCsv(Sample()));
  WriteText(dir / "b" / "fit.json", "{}");
  c = CompareRunFolders(dir / "a", dir / "b");
  EXPECT_FALSE(c.equal());
  EXPECT_EQ(c.missing, std::vector<std::string>{"pareto.csv"});
  EXPECT_EQ(c.extra, std::vector<std::string>{"fit.json"});
  EXPECT_NE(c.Report().find("pareto.csv: missing in the reproduction"), std::string::npos) << c.Report();
}

}  // namespace
}  // namespace pneushield
