// `pneushield reproduce DIR [--out NEW_DIR] [--threads N]`: re-runs DIR/config.resolved.json (any
// kind; an explore shard again as the same shard, read from DIR/shard.json) into NEW_DIR (default
// DIR.reproduced, which must not exist yet or be empty), then compares every CSV table exactly and
// the JSON outputs leaf by leaf (see explore/run_comparison.hpp for what is skipped), prints each
// difference and writes NEW_DIR/reproduce.json.
// Exit codes: 0 the outputs are equal; 2 they differ (the differences are printed); 1 bad input (DIR
// is no finished run, NEW_DIR is not empty, ...).
#include <iostream>

#include "pneushield/app/jobs.hpp"
#include "pneushield/core/error.hpp"
#include "pneushield/explore/run_comparison.hpp"
#include "pneushield/explore/shard.hpp"

namespace pneushield {
namespace fs = std::filesystem;

int RunReproduceCommand(const fs::path& finished_run, const RunContext& context) {
  if (!fs::is_directory(finished_run))
    throw InputError("reproduce: '" + finished_run.string() + "' is not a folder");
  const fs::path config_file = finished_run / "config.resolved.json";
  if (!fs::exists(config_file))
    throw InputError("reproduce: " + config_file.string() + " is missing (not the output folder of a finished run)");
  fs::path out = context.out_dir;
  if (out.empty()) out = finished_run.string() + ".reproduced";
  std::error_code ec;
  if (fs::equivalent(out, finished_run, ec))
    throw InputError("reproduce: --out " + out.string() + " is the finished run's own folder; choose another");
  if (fs::exists(out) && !fs::is_empty(out, ec))
    throw InputError("reproduce: output folder '" + out.string() +
                     "' already exists and is not empty; delete it or give another --out");

  const ExperimentConfig config = LoadExperiment(config_file);
  RunContext run = context;
  run.out_dir = out;
  const fs::path shard_record = finished_run / "shard.json";
  if (fs::exists(shard_record)) {
    const nlohmann::json s = ReadJsonFile(shard_record);
    if (s.contains("shard") && s["shard"].is_object() && s["shard"].value("count", 1) > 1)
      run.shard = Shard{s["shard"].value("index", 0), s["shard"].value("count", 1)}.ToString();
  }
  std::ostream& log = LogStream(context);
  log << "reproduce: re-running " << config_file.string() << " (kind \"" << config.kind << "\")"
      << (run.shard ? " as shard " + *run.shard : "") << " into " << out.string() << "\n";
  const int run_code = RunExperiment(config, run);

  const RunComparison comparison = CompareRunFolders(finished_run, out);
  nlohmann::json record = comparison.ToJson();
  record["original"] = finished_run.string();
  record["reproduction"] = out.string();
  record["run_exit_code"] = run_code;
  WriteFileAtomically(out / "reproduce.json", record.dump(2) + "\n");
  log << comparison.Report();
  return comparison.equal() ? kExitOk : kExitNotConverged;
}

}  // namespace pneushield
