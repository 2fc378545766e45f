// `pneushield loops`: metrics of measured loops. Each file is one test condition; its stroke
// frequency, amplitude and phase are measured, start-up cycles dropped, drift removed and the cycles
// averaged into one loop, whose metrics use the same code as model loops. Exit code 0 (files with
// warnings still load; the warnings are in summary.json and the table), 1 for unreadable input.
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <iostream>
#include <limits>

#include "pneushield/app/characteristics_table.hpp"
#include "pneushield/app/jobs.hpp"
#include "pneushield/core/error.hpp"
#include "pneushield/io/data_section.hpp"

namespace pneushield {
namespace {

// Groups loops whose amplitudes agree within 15 % (rigs undershoot the nominal stroke).
std::vector<std::vector<std::size_t>> AmplitudeGroups(const std::vector<PreprocessedLoop>& loops) {
  std::vector<std::size_t> order(loops.size());
  for (std::size_t i = 0; i < order.size(); ++i) order[i] = i;
  std::sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
    return loops[a].amplitude_m < loops[b].amplitude_m;
  });
  std::vector<std::vector<std::size_t>> groups;
  for (std::size_t i : order) {
    if (groups.empty() || loops[i].amplitude_m > 1.15 * loops[groups.back().front()].amplitude_m) groups.emplace_back();
    groups.back().push_back(i);
  }
  for (auto& g : groups)
    std::sort(g.begin(), g.end(), [&](std::size_t a, std::size_t b) { return loops[a].frequency_Hz < loops[b].frequency_Hz; });
  return groups;
}

DataSection LoopsData(const ExperimentConfig& config) {
  if (config.data.is_null()) throw InputError("data: required for kind \"loops\" (data.files lists the CSV files)");
  return ParseDataSection(config.data, "data");
}

}  // namespace

void ValidateLoopsJob(const ExperimentConfig& config) { (void)LoopsData(config); }

int RunLoopsJob(const ExperimentConfig& config, const RunContext& context) {
  const DataSection data = LoopsData(config);
  StagedOutput staged(context.out_dir);
  const OutputDirectory& out = staged.staging();
  PlotCollector plots(out, config.output.plots);
  ProgressReporter progress("loops", data.files.size(), context.progress);
  const std::vector<PreprocessedLoop> loops = LoadMeasuredLoops(data, context.threads);
  progress.Advance(loops.size());
  progress.Finish();

  Table table;
  table.columns = CharacteristicsColumns(ExcitationMode::kLongitudinal);
  for (const char* extra : {"source_file", "cycles_used", "sample_rate_Hz", "force_noise_N", "warnings"})
    table.columns.push_back(extra);
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const auto groups = AmplitudeGroups(loops);
  std::vector<CurveSet> curves;
  nlohmann::json files = nlohmann::json::array();
  std::vector<std::string> all_warnings;
  for (const auto& group : groups) {
    CurveSet curve;
    double mean_amplitude = 0;
    for (std::size_t i : group) mean_amplitude += loops[i].amplitude_m / group.size();
    curve.label = AmplitudeLabel(mean_amplitude, ExcitationMode::kLongitudinal) + " (measured)";
    curve.style = PlotSeries::Style::kLinesPoints;
    for (std::size_t i : group) {
      const PreprocessedLoop& l = loops[i];
      std::vector<TableCell> row =
          CharacteristicsRow(l.frequency_Hz, l.amplitude_m, &l.metrics, nan, nan);
      const std::string name = std::filesystem::path(l.source_file).filename().string();
      row.insert(row.end(), {name, static_cast<double>(l.cycles_used), l.sample_rate_Hz, l.force_noise_N,
                             Join(l.warnings, "; ")});
      table.AddRow(row);
      curve.frequency_Hz.push_back(l.frequency_Hz);
      curve.k_storage.push_back(l.metrics.k_storage);
      curve.c_eq.push_back(l.metrics.c_eq);
      curve.energy.push_back(l.metrics.energy_per_cycle);
      for (const auto& w : l.warnings) all_warnings.push_back(w);
      files.push_back({{"file", l.source_file},
                       {"frequency_Hz", l.frequency_Hz},
                       {"amplitude_m", l.amplitude_m},
                       {"phase_rad", l.phase_rad},
                       {"sample_rate_Hz", l.sample_rate_Hz},
                       {"cycles_total", l.cycles_total},
                       {"cycles_used", l.cycles_used},
                       {"cycles_dropped", l.cycles_dropped},
                       {"motion_s", {l.motion_begin_s, l.motion_end_s}},
                       {"used_s", {l.used_begin_s, l.used_end_s}},
                       {"force_noise_N", l.force_noise_N},
                       {"reversed", l.reversed},
                       {"k_storage_N_per_m", l.metrics.k_storage},
                       {"c_eq_Ns_per_m", l.metrics.c_eq},
                       {"energy_per_cycle_J", l.metrics.energy_per_cycle},
                       {"loss_angle_deg", l.metrics.loss_angle_rad * 180.0 / M_PI},
                       {"warnings", l.warnings}});
      // Raw cycles faint, averaged loop bold.
      PlotSpec spec = LoopPlot(name + ": " + FormatNumber(std::round(l.frequency_Hz * 1e4) / 1e4) + " Hz, " +
                                   AmplitudeLabel(l.amplitude_m, ExcitationMode::kLongitudinal),
                               ExcitationMode::kLongitudinal);
      for (std::size_t c = 0; c < l.raw_cycle_displacement_m.size(); ++c) {
        PlotSeries raw = LoopSeries("", l.raw_cycle_displacement_m[c], l.raw_cycle_force_N[c], ExcitationMode::kLongitudinal);
        raw.faint = true;
        spec.series.push_back(raw);
      }
      spec.series.push_back(LoopSeries("averaged loop", l.loop.displacement, l.loop.force, ExcitationMode::kLongitudinal));
      plots.Plot("plots/loops/" + std::filesystem::path(name).stem().string() + ".svg", spec);
    }
    curves.push_back(curve);
  }
  out.WriteTable("characteristics.csv", table);
  plots.Panels("plots/characteristics.svg", CharacteristicPanels(curves, ExcitationMode::kLongitudinal),
               "Measured loops: K', C_eq and energy vs frequency");

  nlohmann::json summary = {{"kind", "loops"},
                            {"name", config.name},
                            {"metric_definitions", MetricDefinitions()},
                            {"files", files},
                            {"file_count", loops.size()},
                            {"warnings", all_warnings},
                            {"plot_warnings", plots.warnings()},
                            {"plots", plots.written()},
                            {"status", "ok"}};
  out.WriteJson("summary.json", summary);
  nlohmann::json resolved = config.Resolved();
  resolved["data"] = ToJson(data);
  WriteRunRecords(out, context, resolved, data.files);
  staged.Commit();

  for (const auto& w : all_warnings) std::cerr << "warning: " << w << "\n";
  for (const auto& w : plots.warnings()) std::cerr << "warning: " << w << "\n";
  std::ostream& log = LogStream(context);
  log << "loops: " << loops.size() << " files, " << all_warnings.size() << " warnings\n";
  log << "  results: " << (context.out_dir / "characteristics.csv").string() << "\n";
  if (!plots.written().empty()) log << "  plots:   " << (context.out_dir / "plots").string() << "/\n";
  log << "  summary: " << (context.out_dir / "summary.json").string() << "\n";
  return kExitOk;
}

}  // namespace pneushield
