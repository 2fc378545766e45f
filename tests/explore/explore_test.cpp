#include "pneushield/explore/explore.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <set>

#include "cli/cli_support.hpp"
#include "explore/explore_support.hpp"
#include "pneushield/core/error.hpp"
#include "pneushield/design/objective.hpp"
#include "pneushield/explore/results.hpp"

namespace pneushield {
namespace {

using testing::ReadText;
using testing::ScratchDir;
using testing::SmallExploreConfig;
using testing::WriteText;
namespace fs = std::filesystem;

ExperimentConfig Config(const nlohmann::json& j) { return ParseExperiment(j); }

std::string SpecError(nlohmann::json j) {
  try {
    const ExperimentConfig config = ParseExperiment(j);
    ParseExploreSpec(config);
  } catch (const InputError& e) {
    return e.what();
  }
  return "(no error)";
}

TEST(ExploreSpec, ColumnsNameMetricConditionAndUnits) {
  const ExploreSpec spec = ParseExploreSpec(Config(SmallExploreConfig()));
  const auto columns = ExploreColumns(spec);
  const std::vector<std::string> expected = {"index", "aux_volume_m3", "orifice_diameter_m", "subunit_count",
                                             "k_storage_N_per_m@1Hz@0.001m", "c_eq_Ns_per_m@1Hz@0.001m",
                                             "energy_per_cycle_J@1Hz@0.001m", "k_storage_N_per_m@2Hz@0.001m",
                                             "c_eq_Ns_per_m@2Hz@0.001m", "energy_per_cycle_J@2Hz@0.001m",
                                             "periods_integrated", "status"};
  EXPECT_EQ(columns, expected);
  // No 1.5 Hz in the list: the reference is the nearest frequency, the lower on a tie.
  EXPECT_EQ(spec.reference_frequency_Hz, 1.0);
  EXPECT_EQ(spec.reference_amplitude, 0.001);
  EXPECT_EQ(MetricColumn(ExploreMetric::kEquivalentDamping, 1.5, 0.002, ExcitationMode::kYaw), "c_eq_Nms_per_rad@1.5Hz@0.002rad");
}

// config.resolved.json re-parses to the same sweep and the same identity hash.
TEST(ExploreSpec, ResolvedConfigReparsesToTheSameSweep) {
  const ExperimentConfig config = Config(SmallExploreConfig());
  const ExploreSpec spec = ParseExploreSpec(config);
  const nlohmann::json resolved = ResolvedExploreConfig(config, spec);
  const ExperimentConfig again = ParseExperiment(resolved);
  const ExploreSpec spec2 = ParseExploreSpec(again);
  EXPECT_EQ(spec2.ToJson(), spec.ToJson());
  EXPECT_EQ(ResolvedExploreConfig(again, spec2), resolved);
  EXPECT_EQ(ExploreConfigSha256(ResolvedExploreConfig(again, spec2)), ExploreConfigSha256(resolved));
  // Name, description and output options do not change results, so not the identity either.
  nlohmann::json renamed = resolved;
  renamed["name"] = "other";
  renamed["output"]["plots"] = true;
  EXPECT_EQ(ExploreConfigSha256(renamed), ExploreConfigSha256(resolved));
  renamed["solver"]["rtol"] = 3e-8;  // any value but the default (1e-7)
  EXPECT_NE(ExploreConfigSha256(renamed), ExploreConfigSha256(resolved));
}

TEST(ExploreSpec, InvalidInputNamesKeyValueAndRule) {
  nlohmann::json j = SmallExploreConfig();
  j["explore"]["variables"]["orifice_area_m2"] = {1, 2};
  EXPECT_EQ(SpecError(j).rfind("explore.variables.orifice_area_m2: unknown parameter 'orifice_area_m2' (valid: subunit_count, main_volume_m3,", 0), 0u) << SpecError(j);

  j = SmallExploreConfig();
  j["explore"]["variables"]["aux_volume_m3"] = {0.008, 0.002};
  EXPECT_EQ(SpecError(j), "explore.variables.aux_volume_m3 = [0.008, 0.002]: lower bound must not exceed the upper bound");

  j = SmallExploreConfig();
  j["explore"]["variables"]["subunit_count"] = {2.5, 6};
  EXPECT_EQ(SpecError(j), "explore.variables.subunit_count = [2.5, 6]: subunit_count takes integer bounds");

  j = SmallExploreConfig();
  j["explore"]["variables"]["aux_volume_m3"] = {-0.001, 0.002};
  EXPECT_EQ(SpecError(j).rfind("explore.variables.aux_volume_m3 = [-0.001, 0.002]: bound -0.001 gives an invalid windshield (", 0), 0u) << SpecError(j);

  j = SmallExploreConfig();
  j["explore"]["sampler"] = {{"type", "grid"}, {"points_per_variable", 3}, {"seed", 1}};
  EXPECT_EQ(SpecError(j), "explore.sampler.seed: unknown key (valid here: type, points_per_variable)");

  j = SmallExploreConfig();
  j["explore"]["sampler"]["seed"] = -1;
  EXPECT_EQ(SpecError(j), "explore.sampler.seed = -1: must be an integer >= 0");

  j = SmallExploreConfig();
  j["explore"]["sampler"]["type"] = "halton";
  EXPECT_EQ(SpecError(j), "explore.sampler.type = \"halton\": unknown sampler (valid: grid, latin_hypercube, sobol)");

  j = SmallExploreConfig();
  j["explore"]["metrics"]["frequencies_Hz"] = {1.0, 1.0};
  EXPECT_EQ(SpecError(j), "explore.metrics.frequencies_Hz[1] = 1: listed twice");

  j = SmallExploreConfig();
  j["explore"]["reference"] = {{"frequency_Hz", 1.5}};
  EXPECT_EQ(SpecError(j), "explore.reference.frequency_Hz = 1.5: must be one of explore.metrics.frequencies_Hz [1, 2]");

  j = SmallExploreConfig();
  j["explore"]["objective"] = "minimax";
  EXPECT_EQ(SpecError(j), "explore.objective = \"minimax\": only applies with explore.target");

  j = SmallExploreConfig();
  j["explore"]["budget"] = 3;
  EXPECT_EQ(SpecError(j).substr(0, 30), "explore.budget: unknown key (v");

  j = SmallExploreConfig();
  j.erase("explore");
  EXPECT_EQ(SpecError(j), "explore: missing section (kind \"explore\" needs explore.variables and explore.sampler)");
}

TEST(ExplorePlan, OneAndTwoThreadsGiveIdenticalTables) {
  const ExperimentConfig config = Config(SmallExploreConfig(16));
  const ExplorePlan plan(config, ParseExploreSpec(config));
  ExploreRunOptions one;
  one.threads = 1;
  ExploreRunOptions two;
  two.threads = 2;
  const ExploreRunResult a = RunExplore(plan, one);
  const ExploreRunResult b = RunExplore(plan, two);
  ASSERT_EQ(a.results.rows.size(), 16u);
  EXPECT_EQ(a.failed, 0);
  EXPECT_EQ(FormatCsv(a.results), FormatCsv(b.results));
  // And a point evaluated on its own, out of any sweep, gives its row again: rows depend on their
  // index only.
  EXPECT_EQ(FormatCsv(Table{plan.columns(), {plan.EvaluatePoint(7)}}), FormatCsv(Table{plan.columns(), {a.results.rows[7]}}));
}

// A sweep resumed from a partial journal evaluates only the missing points and ends with the table
// of an uninterrupted run.
TEST(ExplorePlan, ResumeFromPartialJournalEvaluatesOnlyTheRest) {
  ScratchDir dir;
  const ExperimentConfig config = Config(SmallExploreConfig(12));
  const ExplorePlan plan(config, ParseExploreSpec(config));
  ExploreRunOptions options;
  options.threads = 2;
  options.journal = dir / "journal.csv";
  const ExploreRunResult full = RunExplore(plan, options);
  EXPECT_EQ(full.evaluated, 12);
  // Keep the two header lines and the first 5 rows (in completion order).
  const std::string text = ReadText(*options.journal);
  std::size_t pos = 0;
  for (int line = 0; line < 2 + 5; ++line) pos = text.find('\n', pos) + 1;
  WriteText(*options.journal, text.substr(0, pos) + "7,0.0");  // plus a torn line
  const ExploreRunResult resumed = RunExplore(plan, options);
  EXPECT_EQ(resumed.resumed, 5);
  EXPECT_EQ(resumed.evaluated, 7);
  EXPECT_EQ(resumed.journal_discarded_bytes, 5u);
  EXPECT_EQ(FormatCsv(resumed.results), FormatCsv(full.results));
  // The journal now holds every point exactly once.
  const JournalContents contents = ReadJournal(*options.journal);
  std::vector<int> seen(12, 0);
  for (const auto& row : contents.rows) ++seen[static_cast<std::size_t>(std::get<double>(row[0]))];
  EXPECT_EQ(seen, std::vector<int>(12, 1));
  // A finished journal: nothing left to compute.
  const ExploreRunResult again = RunExplore(plan, options);
  EXPECT_EQ(again.evaluated, 0);
  EXPECT_EQ(FormatCsv(again.results), FormatCsv(full.results));
}

TEST(ExplorePlan, ShardsCoverTheSweepOnce) {
  const ExperimentConfig config = Config(SmallExploreConfig(10));
  const ExplorePlan plan(config, ParseExploreSpec(config));
  ExploreRunOptions whole;
  const Table all = RunExplore(plan, whole).results;
  for (int i = 0; i < 3; ++i) {
    ExploreRunOptions part;
    part.shard = Shard{i, 3};
    const Table t = RunExplore(plan, part).results;
    ASSERT_EQ(static_cast<long>(t.rows.size()), part.shard.PointsOwned(10));
    for (std::size_t r = 0; r < t.rows.size(); ++r)
      EXPECT_EQ(FormatCsv(Table{t.columns, {t.rows[r]}}), FormatCsv(Table{t.columns, {all.rows[i + 3 * r]}}));
  }
}

// A solver that cannot converge (cycling with one period allowed) marks every point with the cause
// and NaN metrics instead of failing the sweep.
TEST(ExplorePlan, NumericalFailuresBecomeTheRowStatus) {
  nlohmann::json j = SmallExploreConfig(4);
  j["solver"]["method"] = "cycling";
  j["solver"]["max_periods"] = 1;
  const ExperimentConfig config = Config(j);
  const ExplorePlan plan(config, ParseExploreSpec(config));
  const ExploreRunResult r = RunExplore(plan, {});
  EXPECT_EQ(r.failed, 4);
  const std::size_t status = r.results.ColumnIndex("status");
  const std::size_t k = r.results.ColumnIndex("k_storage_N_per_m@1Hz@0.001m");
  for (const auto& row : r.results.rows) {
    EXPECT_EQ(std::get<std::string>(row[status]), "not_converged");
    EXPECT_TRUE(std::isnan(std::get<double>(row[k])));
  }
  const nlohmann::json summary = SummarizeExplore(plan.spec(), "x", r.results, plan.size(), Shard{}, 5);
  EXPECT_EQ(summary["status"], "some_points_failed");
  EXPECT_EQ(summary["failures_by_cause"]["not_converged"]["count"], 4);
  EXPECT_EQ(summary["points"]["ok"], 0);
}

// The objective column is the design module's objective: scoring the same windshield with the
// design evaluator at the same conditions gives the same number, bit for bit.
TEST(ExplorePlan, ObjectiveIsTheDesignObjective) {
  nlohmann::json j = SmallExploreConfig(3);
  j["explore"]["target"] = {{"maxwell", {{"law", "linear"}, {"series_stiffness_N_per_m", 8.82e6}, {"damping_Ns_per_m", 2.4525e5}}}};
  j["explore"]["objective"] = "minimax";
  const ExperimentConfig config = Config(j);
  const ExplorePlan plan(config, ParseExploreSpec(config));
  ASSERT_EQ(plan.columns()[plan.columns().size() - 3], "objective");
  const DesignTargetValues target = EvaluateTarget(*plan.spec().target, plan.spec().amplitudes,
                                                   plan.spec().frequencies_Hz, config.solver);
  const DesignEvaluator evaluator(DesignProblem::FromTarget(target, ObjectiveKind::kMinimax, ObjectiveWeights{},
                                                            DesignConstraints{}, config.solver));
  for (long i = 0; i < plan.size(); ++i) {
    const auto row = plan.EvaluatePoint(i);
    const DesignEvaluation e = evaluator.Evaluate(plan.PointParams(i));
    ASSERT_TRUE(e.ok()) << e.failure_message;
    EXPECT_EQ(std::get<double>(row[plan.columns().size() - 3]), e.objective) << "point " << i;
    EXPECT_EQ(std::get<double>(row[4]), e.k_storage_N_per_m[0]);
  }
}

// The Pareto front per subunit count keeps exactly the points no other point beats in both K' and C_eq.
TEST(ExploreResults, ParetoFrontIsTheNonDominatedSet) {
  const ExperimentConfig config = Config(SmallExploreConfig(24));
  const ExplorePlan plan(config, ParseExploreSpec(config));
  const Table results = RunExplore(plan, {}).results;
  const Table pareto = ParetoTable(plan.spec(), 5, results);
  ASSERT_FALSE(pareto.rows.empty());
  const std::size_t k = results.ColumnIndex("k_storage_N_per_m@1Hz@0.001m");
  const std::size_t c = results.ColumnIndex("c_eq_Ns_per_m@1Hz@0.001m");
  const std::size_t n = results.ColumnIndex("subunit_count");
  std::set<long> on_front;
  for (const auto& row : pareto.rows) on_front.insert(static_cast<long>(std::get<double>(row[1])));
  for (const auto& a : results.rows) {
    bool dominated = false;
    for (const auto& b : results.rows) {
      if (std::get<double>(b[n]) != std::get<double>(a[n])) continue;
      const double ka = std::get<double>(a[k]), ca = std::get<double>(a[c]);
      const double kb = std::get<double>(b[k]), cb = std::get<double>(b[c]);
      dominated = dominated || (kb >= ka && cb >= ca && (kb > ka || cb > ca));
    }
    EXPECT_EQ(on_front.count(static_cast<long>(std::get<double>(a[0]))) == 1, !dominated)
        << "point " << std::get<double>(a[0]);
  }
}

}  // namespace
}  // namespace pneushield
