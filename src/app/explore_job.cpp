// `pneushield explore` (kind "explore") and `pneushield merge`.
//
// explore --config FILE --out DIR [--threads N] [--shard i/N] [--progress auto|jsonl|quiet]
//   Evaluates the sweep (or shard i of N: the points with index % N == i) and writes into DIR:
//   results.csv (one row per point, sorted by index), pareto.csv, summary.json, shard.json,
//   plots/*.svg, config.resolved.json, provenance.json. Every finished point is first appended to
//   DIR/journal.csv; a run that is killed and restarted with the same command continues from it.
//   The journal stays after the run: re-running the finished command rebuilds the outputs without
//   computing anything; delete it (or use a new DIR) to recompute.
// merge --out DIR SHARD_DIR...
//   Checks the shards (same config, every shard of N present exactly once, complete tables) and
//   writes the same outputs as the unsharded run; results.csv and pareto.csv are byte-identical to
//   the unsharded run's.
// Exit codes: 0 ok; 1 bad input (config, --shard, journal of another config, shard set); 2 some
// points failed numerically (their rows hold NaN metrics and the cause in "status"; outputs written).
#include <algorithm>
#include <chrono>
#include <iostream>
#include <map>
#include <memory>

#include "pneushield/app/job_reports.hpp"
#include "pneushield/app/jobs.hpp"
#include "pneushield/core/error.hpp"
#include "pneushield/explore/explore.hpp"
#include "pneushield/explore/results.hpp"
#include "pneushield/report/plot.hpp"

namespace pneushield {
namespace fs = std::filesystem;

namespace {

constexpr const char* kJournalFile = "journal.csv";

nlohmann::json ShardRecord(const ExplorePlan& plan, const Shard& shard) {
  return {{"explore_config_sha256", plan.config_sha256()},
          {"shard", {{"index", shard.index}, {"count", shard.count}}},
          {"points_total", plan.size()},
          {"points_in_shard", shard.PointsOwned(plan.size())}};
}

std::vector<std::string> DataFiles(const ExploreSpec& spec) {
  if (spec.target && spec.target->source == TargetSource::kFiles) return spec.target->files;
  return {};
}

// Everything an explore folder holds besides the journal; shared by explore and merge so that a
// merge writes what the unsharded run writes.
nlohmann::json WriteExploreOutputs(const OutputDirectory& out, const ExplorePlan& plan, const Table& results,
                                   const Shard& shard, nlohmann::json execution, const RunContext& context) {
  const ExploreSpec& spec = plan.spec();
  const int base_count = plan.config().windshield.subunit_count;
  const Table pareto = ParetoTable(spec, base_count, results);
  out.WriteTable("results.csv", results);
  out.WriteTable("pareto.csv", pareto);
  out.WriteJson("shard.json", ShardRecord(plan, shard));

  PlotCollector plots(out, plan.config().output.plots);
  for (const auto& [name, heatmap] : ExploreHeatmaps(spec, results)) plots.Heatmap(name, heatmap);
  plots.Plot("plots/pareto_front.svg", ParetoPlot(spec, results, pareto));

  nlohmann::json summary = SummarizeExplore(spec, plan.config().name, results, plan.size(), shard, base_count);
  summary["outputs"] = {"results.csv", "pareto.csv", "summary.json", "shard.json", "config.resolved.json",
                        "provenance.json"};
  summary["plots"] = plots.written();
  summary["warnings"] = plots.warnings();
  summary["execution"] = std::move(execution);
  out.WriteJson("summary.json", summary);
  std::optional<std::uint64_t> seed;
  if (spec.sampler.type != SamplerType::kGrid) seed = spec.sampler.seed;
  WriteRunRecords(out, context, plan.resolved_config(), DataFiles(spec), seed);
  for (const auto& w : plots.warnings()) std::cerr << "warning: " << w << "\n";
  return summary;
}

void LogOutcome(std::ostream& log, const std::string& command, const nlohmann::json& summary, const fs::path& dir) {
  const auto& points = summary["points"];
  log << command << ": " << points["in_table"].get<long>() << " points, " << points["failed"].get<long>() << " failed";
  if (!summary["failures_by_cause"].empty()) {
    log << " (";
    bool first = true;
    for (auto it = summary["failures_by_cause"].begin(); it != summary["failures_by_cause"].end(); ++it) {
      log << (first ? "" : ", ") << it.key() << ": " << it.value()["count"].get<long>();
      first = false;
    }
    log << ")";
  }
  log << "\n  results: " << (dir / "results.csv").string() << "\n  summary: " << (dir / "summary.json").string() << "\n";
}

struct ShardFolder {
  fs::path dir;
  Shard shard;
  std::string config_sha256;
  long points_total = 0;
};

ShardFolder ReadShardFolder(const fs::path& dir) {
  const fs::path record = dir / "shard.json";
  if (!fs::is_directory(dir)) throw InputError("merge: '" + dir.string() + "' is not a folder");
  if (!fs::exists(record))
    throw InputError("merge: " + record.string() + " is missing (not the folder of a finished explore run or shard)");
  const nlohmann::json j = ReadJsonFile(record);
  ShardFolder s;
  s.dir = dir;
  try {
    s.config_sha256 = j.at("explore_config_sha256").get<std::string>();
    s.shard.index = j.at("shard").at("index").get<int>();
    s.shard.count = j.at("shard").at("count").get<int>();
    s.points_total = j.at("points_total").get<long>();
  } catch (const nlohmann::json::exception& error) {
    throw InputError("merge: " + record.string() + ": not a shard record (" + error.what() + ")");
  }
  if (s.shard.count < 1 || s.shard.index < 0 || s.shard.index >= s.shard.count)
    throw InputError("merge: " + record.string() + ": invalid shard " + s.shard.ToString());
  return s;
}

}  // namespace

void ValidateExploreJob(const ExperimentConfig& config) { (void)ParseExploreSpec(config); }

int RunExploreJob(const ExperimentConfig& config, const RunContext& context) {
  const Shard shard = context.shard ? ParseShard(*context.shard) : Shard{};
  ExploreSpec spec = ParseExploreSpec(config);
  const ExplorePlan plan(config, std::move(spec));
  std::ostream& log = LogStream(context);

  // The journal lives in the final folder (it must outlive a killed process); everything else is
  // staged once the points are done and committed at the end, so a kill leaves only the journal.
  std::error_code ec;
  fs::create_directories(context.out_dir, ec);
  if (ec) throw InputError("cannot create folder '" + context.out_dir.string() + "': " + ec.message());

  std::unique_ptr<ProgressReporter> progress;
  ExploreRunOptions options;
  options.threads = context.threads;
  options.shard = shard;
  options.journal = context.out_dir / kJournalFile;
  const long owned = shard.PointsOwned(plan.size());
  options.on_resume = [&](long resumed) {
    if (resumed > 0)
      log << "explore: resuming from " << options.journal->string() << ": " << resumed << " of " << owned
          << " points already done\n";
    progress = std::make_unique<ProgressReporter>(
        shard.whole() ? "explore" : "explore shard " + shard.ToString(), static_cast<std::size_t>(owned - resumed),
        context.progress);
  };
  options.on_point = [&]() { progress->Advance(); };
  const ExploreRunResult run = RunExplore(plan, options);
  progress->Finish();
  if (run.journal_discarded_bytes > 0)
    log << "explore: discarded a torn journal line (" << run.journal_discarded_bytes << " bytes) left by an interrupted run\n";

  nlohmann::json execution = {{"seconds", run.seconds},
                              {"threads", context.threads},
                              {"points_evaluated", run.evaluated},
                              {"points_resumed", run.resumed},
                              {"points_per_second", run.seconds > 0 && run.evaluated > 0 ? run.evaluated / run.seconds : 0.0},
                              {"journal", kJournalFile},
                              {"journal_discarded_bytes", run.journal_discarded_bytes}};
  StagedOutput staged(context.out_dir);
  const nlohmann::json summary = WriteExploreOutputs(staged.staging(), plan, run.results, shard, execution, context);
  staged.Commit();
  LogOutcome(log, shard.whole() ? "explore" : "explore shard " + shard.ToString(), summary, context.out_dir);
  return run.failed ? kExitNotConverged : kExitOk;
}

int RunMergeCommand(const std::vector<fs::path>& shard_dirs, const RunContext& context) {
  const auto t0 = std::chrono::steady_clock::now();
  if (shard_dirs.empty()) throw InputError("merge: give the shard output folders to merge");
  std::vector<ShardFolder> shards;
  for (const auto& dir : shard_dirs) shards.push_back(ReadShardFolder(dir));

  const ShardFolder& first = shards.front();
  std::map<int, fs::path> seen;
  for (const auto& s : shards) {
    if (s.config_sha256 != first.config_sha256)
      throw InputError("merge: " + s.dir.string() + " is a shard of another configuration (explore_config_sha256 " +
                       s.config_sha256 + ", " + first.dir.string() + " has " + first.config_sha256 + ")");
    if (s.shard.count != first.shard.count)
      throw InputError("merge: " + s.dir.string() + " is shard " + s.shard.ToString() + " but " + first.dir.string() +
                       " is shard " + first.shard.ToString() + ": all shards must split the sweep the same way");
    const auto [it, inserted] = seen.emplace(s.shard.index, s.dir);
    if (!inserted)
      throw InputError("merge: shard " + s.shard.ToString() + " given twice: " + it->second.string() + " and " +
                       s.dir.string());
  }
  std::vector<std::string> missing;
  for (int i = 0; i < first.shard.count; ++i)
    if (!seen.count(i)) missing.push_back(Shard{i, first.shard.count}.ToString());
  if (!missing.empty()) {
    std::string list;
    for (const auto& m : missing) list += (list.empty() ? "" : ", ") + m;
    throw InputError("merge: shard" + std::string(missing.size() > 1 ? "s " : " ") + list + " missing (given " +
                     std::to_string(shards.size()) + " of " + std::to_string(first.shard.count) + ")");
  }

  // The plan from the shards' resolved config; its hash must be the one the shards recorded.
  const ExperimentConfig config = LoadExperiment(first.dir / "config.resolved.json");
  const ExplorePlan plan(config, ParseExploreSpec(config));
  if (plan.config_sha256() != first.config_sha256)
    throw InputError("merge: " + (first.dir / "config.resolved.json").string() +
                     " does not hash to the shard's explore_config_sha256 (edited, or written by another version)");

  Table merged;
  merged.columns = plan.columns();
  merged.rows.resize(static_cast<std::size_t>(plan.size()));
  const std::size_t dims = plan.spec().variables.size();
  for (const auto& s : shards) {
    const fs::path file = s.dir / "results.csv";
    const Table t = ReadCsvFile(file);
    if (t.columns != plan.columns())
      throw InputError("merge: " + file.string() + ": columns differ from the configuration's");
    const long expected = s.shard.PointsOwned(plan.size());
    if (static_cast<long>(t.rows.size()) != expected)
      throw InputError("merge: " + file.string() + ": " + std::to_string(t.rows.size()) + " rows, shard " +
                       s.shard.ToString() + " of " + std::to_string(plan.size()) + " points has " +
                       std::to_string(expected));
    for (std::size_t r = 0; r < t.rows.size(); ++r) {
      const long index = s.shard.index + static_cast<long>(r) * s.shard.count;
      const double* cell = std::get_if<double>(&t.rows[r][0]);
      bool ok = cell && *cell == static_cast<double>(index);
      for (std::size_t d = 0; ok && d < dims; ++d) {
        const double* v = std::get_if<double>(&t.rows[r][1 + d]);
        ok = v && *v == plan.points()[index][d];
      }
      if (!ok)
        throw InputError("merge: " + file.string() + ":" + std::to_string(r + 2) + ": expected the row of point " +
                         std::to_string(index) + " with this sweep's variable values");
      merged.rows[static_cast<std::size_t>(index)] = t.rows[r];
    }
  }

  StagedOutput staged(context.out_dir);
  nlohmann::json merged_from = nlohmann::json::array();
  for (const auto& s : shards) merged_from.push_back({{"folder", s.dir.string()}, {"shard", s.shard.ToString()}});
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  const nlohmann::json execution = {{"seconds", seconds}, {"merged_shards", merged_from}};
  const nlohmann::json summary = WriteExploreOutputs(staged.staging(), plan, merged, Shard{}, execution, context);
  staged.Commit();
  // The merge writes what the unsharded run writes, its report included.
  WriteHtmlReport(context.out_dir, "explore", &ExploreReport);
  LogOutcome(LogStream(context), "merge of " + std::to_string(shards.size()) + " shards", summary, context.out_dir);
  return CountFailures(merged) ? kExitNotConverged : kExitOk;
}

}  // namespace pneushield
