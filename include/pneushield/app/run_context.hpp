#pragma once
// What every command shares: where outputs go, threads, progress mode, and the records written into
// every output folder (config.resolved.json, provenance.json). Commands return their exit code:
// 0 ok, 2 a numerical result did not converge (outputs still written, marked in summary.json).
// Bad input throws InputError (exit 1); an unexpected exception is exit 3; a broken invariant aborts
// (PNEUSHIELD_CHECK).
#include <chrono>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <map>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "pneushield/config/experiment.hpp"
#include "pneushield/report/output.hpp"
#include "pneushield/report/progress.hpp"

namespace pneushield {

constexpr int kExitOk = 0;
constexpr int kExitBadInput = 1;
constexpr int kExitNotConverged = 2;
constexpr int kExitInternal = 3;

struct RunContext {
  std::string command;                // e.g. "characterize"
  std::vector<std::string> arguments; // argv as given
  std::filesystem::path out_dir;      // final output folder
  int threads = 1;
  ProgressMode progress = ProgressMode::kAuto;
  std::optional<std::string> shard;   // "i/N" (explore)
  std::chrono::system_clock::time_point started = std::chrono::system_clock::now();
  std::ostream* log = nullptr;        // human-readable summary lines (stdout by default)
};

// Writes config.resolved.json and provenance.json into the (staging) folder.
void WriteRunRecords(const OutputDirectory& out, const RunContext& context, const nlohmann::json& resolved_config,
                     const std::vector<std::string>& data_files, std::optional<std::uint64_t> seed = std::nullopt);

// Renders a plot and collects a warning instead of failing when gnuplot is missing.
class PlotCollector {
 public:
  explicit PlotCollector(const OutputDirectory& out, bool enabled) : out_(out), enabled_(enabled) {}
  void Plot(const std::string& name, const struct PlotSpec& spec);
  void Panels(const std::string& name, const std::vector<struct PlotSpec>& panels, const std::string& title,
              int columns = 1);
  void Heatmap(const std::string& name, const struct HeatmapSpec& spec);
  const std::vector<std::string>& written() const { return written_; }
  const std::vector<std::string>& warnings() const { return warnings_; }

 private:
  void Record(const std::string& name, const std::optional<std::string>& warning);
  const OutputDirectory& out_;
  bool enabled_;
  std::vector<std::string> written_;
  std::vector<std::string> warnings_;
};

std::ostream& LogStream(const RunContext& context);

// A variant's folder name: its label in lower case, every run of other characters one '-', no '-' at
// either end ("DW, 12 subunits" -> "dw-12-subunits"); "variant" when nothing is left.
std::string Slug(const std::string& label);

// Dispatch on the config's kind (commands "run", "reproduce" and the per-kind commands); see app/job_kinds.hpp.
int RunExperiment(const ExperimentConfig& config, const RunContext& context);

}  // namespace pneushield
