// The explore, merge and reproduce commands through the real CLI binary.
#include <gtest/gtest.h>

#include "cli/cli_support.hpp"
#include "explore/explore_support.hpp"
#include "pneushield/config/experiment.hpp"
#include "pneushield/explore/run_comparison.hpp"
#include "pneushield/report/output.hpp"

namespace pneushield {
namespace {

using testing::CliResult;
using testing::ReadText;
using testing::RunCli;
using testing::ScratchDir;
using testing::SmallExploreConfig;
using testing::WriteText;
namespace fs = std::filesystem;

class ExploreCli : public ::testing::Test {
 protected:
  // Writes the config and returns its path.
  fs::path Config(const nlohmann::json& config, const std::string& name = "sweep.json") {
    const fs::path path = dir_ / name;
    WriteText(path, config.dump(2));
    return path;
  }
  CliResult Run(const std::vector<std::string>& args, const std::string& log = "cli") {
    return RunCli(args, dir_.path(), dir_ / (log + std::to_string(++runs_)));
  }
  CliResult Explore(const fs::path& config, const std::string& out, std::vector<std::string> extra = {}) {
    std::vector<std::string> args = {"explore", "--config", config.string(), "--out", (dir_ / out).string(),
                                     "--progress", "quiet"};
    args.insert(args.end(), extra.begin(), extra.end());
    return Run(args);
  }
  std::string File(const std::string& relative) { return ReadText(dir_ / relative); }

  ScratchDir dir_;
  int runs_ = 0;
};

// Sharded runs (2 and 3 shards) merged give the unsharded run's tables byte for byte, and the same
// summary up to execution facts.
TEST_F(ExploreCli, ShardedRunsMergeToTheUnshardedRunBitForBit) {
  const fs::path config = Config(SmallExploreConfig(24));
  const CliResult whole = Explore(config, "whole", {"--threads", "2"});
  ASSERT_EQ(whole.exit_code, 0) << whole.Describe();
  for (int n : {2, 3}) {
    std::vector<std::string> merge = {"merge", "--out", (dir_ / ("merged" + std::to_string(n))).string()};
    for (int i = 0; i < n; ++i) {
      const std::string out = "shard" + std::to_string(i) + "of" + std::to_string(n);
      const CliResult r = Explore(config, out, {"--shard", std::to_string(i) + "/" + std::to_string(n)});
      ASSERT_EQ(r.exit_code, 0) << r.Describe();
      merge.push_back((dir_ / out).string());
    }
    const CliResult m = Run(merge);
    ASSERT_EQ(m.exit_code, 0) << m.Describe();
    const std::string merged = "merged" + std::to_string(n);
    EXPECT_EQ(File(merged + "/results.csv"), File("whole/results.csv")) << n << " shards";
    EXPECT_EQ(File(merged + "/pareto.csv"), File("whole/pareto.csv")) << n << " shards";
    EXPECT_EQ(ReadCsvFile(dir_ / merged / "results.csv").rows.size(), 24u);
    const RunComparison c = CompareRunFolders(dir_ / "whole", dir_ / merged);
    EXPECT_TRUE(c.equal()) << c.Report();
  }
}

TEST_F(ExploreCli, MergeDetectsMissingDuplicatedAndForeignShards) {
  const fs::path config = Config(SmallExploreConfig(9));
  for (int i = 0; i < 3; ++i)
    ASSERT_EQ(Explore(config, "s" + std::to_string(i), {"--shard", std::to_string(i) + "/3"}).exit_code, 0);
  const std::string s0 = (dir_ / "s0").string(), s1 = (dir_ / "s1").string(), s2 = (dir_ / "s2").string();
  const std::string out = (dir_ / "merged").string();

  CliResult r = Run({"merge", "--out", out, s0, s2});
  EXPECT_EQ(r.exit_code, 1) << r.Describe();
  EXPECT_NE(r.err.find("merge: shard 1/3 missing (given 2 of 3)"), std::string::npos) << r.err;

  r = Run({"merge", "--out", out, s0, s1, s1, s2});
  EXPECT_EQ(r.exit_code, 1) << r.Describe();
  EXPECT_NE(r.err.find("merge: shard 1/3 given twice: " + s1 + " and " + s1), std::string::npos) << r.err;

  nlohmann::json other = SmallExploreConfig(9);
  other["explore"]["sampler"]["seed"] = 12;
  ASSERT_EQ(Explore(Config(other, "other.json"), "o1", {"--shard", "1/3"}).exit_code, 0);
  r = Run({"merge", "--out", out, s0, (dir_ / "o1").string(), s2});
  EXPECT_EQ(r.exit_code, 1) << r.Describe();
  EXPECT_NE(r.err.find("is a shard of another configuration"), std::string::npos) << r.err;

  // A shard whose table lost a row (e.g. copied while incomplete) is refused too.
  Table t = ReadCsvFile(dir_ / "s2" / "results.csv");
  t.rows.pop_back();
  WriteText(dir_ / "s2" / "results.csv", FormatCsv(t));
  r = Run({"merge", "--out", out, s0, s1, s2});
  EXPECT_EQ(r.exit_code, 1) << r.Describe();
  EXPECT_NE(r.err.find("2 rows, shard 2/3 of 9 points has 3"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(dir_ / "merged"));  // nothing written by a refused merge
}

TEST_F(ExploreCli, OneAndTwoThreadsWriteIdenticalTables) {
  const fs::path config = Config(SmallExploreConfig(16));
  ASSERT_EQ(Explore(config, "t1", {"--threads", "1"}).exit_code, 0);
  ASSERT_EQ(Explore(config, "t2", {"--threads", "2"}).exit_code, 0);
  EXPECT_EQ(File("t1/results.csv"), File("t2/results.csv"));
  EXPECT_EQ(File("t1/pareto.csv"), File("t2/pareto.csv"));
}

TEST_F(ExploreCli, JournalOfAnotherConfigIsRefusedWithExitCode1) {
  const fs::path config = Config(SmallExploreConfig(6));
  ASSERT_EQ(Explore(config, "run").exit_code, 0);
  nlohmann::json changed = SmallExploreConfig(6);
  changed["solver"]["rtol"] = 3e-8;  // any value but the default (1e-7)
  const CliResult r = Explore(Config(changed, "changed.json"), "run");
  EXPECT_EQ(r.exit_code, 1) << r.Describe();
  EXPECT_NE(r.err.find("journal.csv: journal belongs to a different configuration"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("use another --out folder, or delete the journal"), std::string::npos) << r.err;
}

TEST_F(ExploreCli, BadShardIsAnInputError) {
  const CliResult r = Explore(Config(SmallExploreConfig(6)), "run", {"--shard", "2/2"});
  EXPECT_EQ(r.exit_code, 1) << r.Describe();
  EXPECT_NE(r.err.find("--shard = \"2/2\": i must be in [0, N-1] = [0, 1] (shards are 0-based)"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(dir_ / "run"));
}

// Points that fail numerically are rows with their cause and NaN metrics; outputs are written and
// the exit code is 2.
TEST_F(ExploreCli, FailedPointsAreMarkedAndGiveExitCode2) {
  nlohmann::json j = SmallExploreConfig(4);
  j["solver"]["method"] = "cycling";
  j["solver"]["max_periods"] = 1;
  const CliResult r = Explore(Config(j), "run");
  EXPECT_EQ(r.exit_code, 2) << r.Describe();
  const nlohmann::json summary = ReadJsonFile(dir_ / "run" / "summary.json");
  EXPECT_EQ(summary["status"], "some_points_failed");
  EXPECT_EQ(summary["failures_by_cause"]["not_converged"]["count"], 4);
  const Table t = ReadCsvFile(dir_ / "run" / "results.csv");
  EXPECT_EQ(std::get<std::string>(t.rows[0][t.ColumnIndex("status")]), "not_converged");
}

TEST_F(ExploreCli, ProgressJsonLinesEndWithDone) {
  const CliResult r = Explore(Config(SmallExploreConfig(6)), "run", {});
  ASSERT_EQ(r.exit_code, 0);
  EXPECT_TRUE(r.err.empty()) << "quiet mode wrote: " << r.err;
  const CliResult j = Run({"explore", "--config", (dir_ / "sweep.json").string(), "--out", (dir_ / "run2").string(),
                           "--progress", "jsonl"});
  ASSERT_EQ(j.exit_code, 0) << j.Describe();
  std::istringstream lines(j.err);
  std::string line, last;
  int events = 0;
  while (std::getline(lines, line)) {
    const auto event = nlohmann::json::parse(line);  // every line is JSON
    EXPECT_EQ(event["task"], "explore");
    ++events;
    last = line;
  }
  ASSERT_GE(events, 1);
  const auto done = nlohmann::json::parse(last);
  EXPECT_EQ(done["event"], "done");
  EXPECT_EQ(done["done"], 6);
  EXPECT_EQ(done["total"], 6);
}

// Re-running a finished command rebuilds the outputs from the journal without computing anything.
TEST_F(ExploreCli, RerunOfAFinishedRunComputesNothing) {
  const fs::path config = Config(SmallExploreConfig(6));
  ASSERT_EQ(Explore(config, "run").exit_code, 0);
  const std::string first = File("run/results.csv");
  ASSERT_EQ(Explore(config, "run").exit_code, 0);
  EXPECT_EQ(File("run/results.csv"), first);
  const nlohmann::json summary = ReadJsonFile(dir_ / "run" / "summary.json");
  EXPECT_EQ(summary["execution"]["points_evaluated"], 0);
  EXPECT_EQ(summary["execution"]["points_resumed"], 6);
}

// Every output folder holds config.resolved.json and provenance.json; reproduce re-runs the
// resolved config and finds the outputs equal, and finds a tampered table.
TEST_F(ExploreCli, ReproducePassesOnAFinishedRunAndReportsATamperedTable) {
  nlohmann::json j = SmallExploreConfig(6);
  j["output"]["plots"] = true;  // plots are produced but not compared
  ASSERT_EQ(Explore(Config(j), "run", {"--threads", "2"}).exit_code, 0);
  EXPECT_TRUE(fs::exists(dir_ / "run" / "config.resolved.json"));
  EXPECT_TRUE(fs::exists(dir_ / "run" / "provenance.json"));
  CliResult r = Run({"reproduce", (dir_ / "run").string(), "--out", (dir_ / "again").string()});
  EXPECT_EQ(r.exit_code, 0) << r.Describe();
  EXPECT_NE(r.out.find("reproduced: "), std::string::npos) << r.out;
  EXPECT_TRUE(ReadJsonFile(dir_ / "again" / "reproduce.json")["equal"].get<bool>());

  Table t = ReadCsvFile(dir_ / "run" / "results.csv");
  const std::size_t c = t.ColumnIndex("c_eq_Ns_per_m@2Hz@0.001m");
  t.rows[3][c] = std::get<double>(t.rows[3][c]) * (1 + 1e-15);
  WriteText(dir_ / "run" / "results.csv", FormatCsv(t));
  r = Run({"reproduce", (dir_ / "run").string(), "--out", (dir_ / "again2").string()});
  EXPECT_EQ(r.exit_code, 2) << r.Describe();
  EXPECT_NE(r.out.find("results.csv: row 4 (index 3), column c_eq_Ns_per_m@2Hz@0.001m: "), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("NOT reproduced: 1 of"), std::string::npos) << r.out;

  // An occupied output folder is refused rather than mixed into.
  r = Run({"reproduce", (dir_ / "run").string(), "--out", (dir_ / "again").string()});
  EXPECT_EQ(r.exit_code, 1) << r.Describe();
}

// A shard folder reproduces as the same shard.
TEST_F(ExploreCli, ReproduceOfAShardRerunsTheShard) {
  ASSERT_EQ(Explore(Config(SmallExploreConfig(7)), "s1", {"--shard", "1/2"}).exit_code, 0);
  const CliResult r = Run({"reproduce", (dir_ / "s1").string(), "--out", (dir_ / "s1again").string()});
  EXPECT_EQ(r.exit_code, 0) << r.Describe();
  EXPECT_EQ(File("s1again/results.csv"), File("s1/results.csv"));
}

}  // namespace
}  // namespace pneushield
