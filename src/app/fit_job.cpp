// `pneushield fit`: identify model parameters from measured loops (README "Config reference", `fit`).
// Each measurement file is one test condition (read and preprocessed as by `loops`); the model is
// simulated at each condition's measured frequency, amplitude and phase and fitted by Ceres.
//
// Exit codes: 0 the best start converged, even when the fit is poor (a poor fit is a result, not a
// numerical failure: fit.json says fit_quality "poor", with per-condition r_squared and warnings);
// 2 no start converged (iteration limit, or no start point could be simulated), outputs written
// and marked status "not_converged"; 1 bad input (config keys, data files, bounds).
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <iostream>
#include <limits>

#include "pneushield/app/characteristics_table.hpp"
#include "pneushield/app/jobs.hpp"
#include "pneushield/core/error.hpp"
#include "pneushield/fit/fit_config.hpp"
#include "pneushield/fit/fit_report.hpp"
#include "pneushield/io/data_section.hpp"
#include "pneushield/report/plot.hpp"

namespace pneushield {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

std::string FileName(const std::string& path) { return std::filesystem::path(path).filename().string(); }

// Groups conditions whose amplitudes agree within 15 % (rigs undershoot the nominal stroke).
std::vector<std::vector<std::size_t>> AmplitudeGroups(const std::vector<ConditionFit>& conditions) {
  std::vector<std::size_t> order(conditions.size());
  for (std::size_t i = 0; i < order.size(); ++i) order[i] = i;
  std::sort(order.begin(), order.end(),
            [&](std::size_t a, std::size_t b) { return conditions[a].amplitude_m < conditions[b].amplitude_m; });
  std::vector<std::vector<std::size_t>> groups;
  for (std::size_t i : order) {
    if (groups.empty() || conditions[i].amplitude_m > 1.15 * conditions[groups.back().front()].amplitude_m)
      groups.emplace_back();
    groups.back().push_back(i);
  }
  for (auto& g : groups)
    std::sort(g.begin(), g.end(),
              [&](std::size_t a, std::size_t b) { return conditions[a].frequency_Hz < conditions[b].frequency_Hz; });
  return groups;
}

Table CharacteristicsComparison(const FitResult& r) {
  Table table;
  table.columns = CharacteristicsColumns(ExcitationMode::kLongitudinal);  // the fitted model's loop
  for (const char* extra : {"source_file", "measured_k_storage_N_per_m", "measured_k_loss_N_per_m",
                            "measured_c_eq_Ns_per_m", "measured_energy_per_cycle_J", "measured_k_extremes_N_per_m",
                            "r_squared", "rms_residual_N", "force_offset_N"})
    table.columns.push_back(extra);
  for (const ConditionFit& c : r.conditions) {
    std::vector<TableCell> row = CharacteristicsRow(c.frequency_Hz, c.amplitude_m, c.simulated ? &c.fitted_metrics : nullptr,
                                                    c.simulated ? c.min_pressure_ratio : kNaN, kNaN);
    const LoopMetrics& m = c.measured_metrics;
    row.insert(row.end(), {FileName(c.label), m.k_storage, m.k_loss, m.c_eq, m.energy_per_cycle, m.k_extremes,
                           c.r_squared, c.rms_residual_N, c.force_offset_N});
    table.AddRow(row);
  }
  return table;
}

// Measured and fitted force at every phase point of every condition.
Table LoopsTable(const FitResult& r, const std::vector<FitCondition>& conditions) {
  Table table;
  table.columns = {"condition", "source_file", "phase_rad", "displacement_m", "force_measured_N", "force_fitted_N",
                   "residual_N", "sigma_N"};
  for (std::size_t i = 0; i < r.conditions.size(); ++i) {
    const ConditionFit& c = r.conditions[i];
    const std::size_t m = c.measured_force_N.size();
    for (std::size_t j = 0; j < m; ++j) {
      const double phase = std::fmod(c.phase_of_first_sample_rad + 2.0 * M_PI * j / m, 2.0 * M_PI);
      const double fitted = c.simulated ? c.fitted_force_N[j] : kNaN;
      table.AddRow({static_cast<double>(i), FileName(c.label), phase, c.displacement_m.empty() ? kNaN : c.displacement_m[j],
                    c.measured_force_N[j], fitted, fitted - c.measured_force_N[j], conditions[i].sigma_N[j]});
    }
  }
  return table;
}

void Plots(const FitResult& r, PlotCollector& plots, const std::string& device) {
  const ExcitationMode mode = ExcitationMode::kLongitudinal;
  // Measured (points) and fitted (line) loop per condition.
  for (const ConditionFit& c : r.conditions) {
    const std::string name = FileName(c.label);
    PlotSpec spec = LoopPlot(name + ": " + FormatNumber(std::round(c.frequency_Hz * 1e4) / 1e4) + " Hz, " +
                                 AmplitudeLabel(c.amplitude_m, mode) + (c.simulated ? ", r² = " +
                                 FormatNumber(std::round(c.r_squared * 1e4) / 1e4) : ", not simulated"),
                             mode);
    PlotSeries measured = LoopSeries("measured (averaged)", c.displacement_m, c.measured_force_N, mode);
    measured.style = PlotSeries::Style::kPoints;
    measured.style_index = 0;
    spec.series.push_back(measured);
    if (c.simulated) {
      PlotSeries fitted = LoopSeries("fitted " + device, c.displacement_m, c.fitted_force_N, mode);
      fitted.style_index = 1;
      spec.series.push_back(fitted);
    }
    plots.Plot("plots/loops/" + std::filesystem::path(name).stem().string() + ".svg", spec);
  }
  // K', C_eq, E vs frequency: measured points, fitted lines, one colour per amplitude group.
  std::vector<CurveSet> curves;
  for (const auto& group : AmplitudeGroups(r.conditions)) {
    double mean_amplitude = 0.0;
    for (std::size_t i : group) mean_amplitude += r.conditions[i].amplitude_m / group.size();
    CurveSet measured, fitted;
    measured.label = AmplitudeLabel(mean_amplitude, mode) + " measured";
    measured.style = PlotSeries::Style::kPoints;
    fitted.label = AmplitudeLabel(mean_amplitude, mode) + " fitted";
    fitted.style = PlotSeries::Style::kLines;
    for (std::size_t i : group) {
      const ConditionFit& c = r.conditions[i];
      measured.frequency_Hz.push_back(c.frequency_Hz);
      measured.k_storage.push_back(c.measured_metrics.k_storage);
      measured.c_eq.push_back(c.measured_metrics.c_eq);
      measured.energy.push_back(c.measured_metrics.energy_per_cycle);
      if (!c.simulated) continue;
      fitted.frequency_Hz.push_back(c.frequency_Hz);
      fitted.k_storage.push_back(c.fitted_metrics.k_storage);
      fitted.c_eq.push_back(c.fitted_metrics.c_eq);
      fitted.energy.push_back(c.fitted_metrics.energy_per_cycle);
    }
    curves.push_back(measured);
    curves.push_back(fitted);
  }
  std::vector<PlotSpec> panels = CharacteristicPanels(curves, mode);
  for (PlotSpec& panel : panels)
    for (std::size_t s = 0; s < panel.series.size(); ++s) panel.series[s].style_index = static_cast<int>(s / 2);
  plots.Panels("plots/characteristics.svg", panels, "Measured (points) and fitted (lines): " + device);
  // Residuals by phase.
  PlotSpec residuals{"Residuals by phase (fitted - measured)", "phase of the stroke [deg]", "residual [N]", false, false, {}};
  for (const ConditionFit& c : r.conditions) {
    if (!c.simulated) continue;
    PlotSeries s{FileName(c.label), {}, {}, PlotSeries::Style::kPoints};
    const std::size_t m = c.measured_force_N.size();
    for (std::size_t j = 0; j < m; ++j) {
      s.x.push_back(std::fmod(c.phase_of_first_sample_rad + 2.0 * M_PI * j / m, 2.0 * M_PI) * 180.0 / M_PI);
      s.y.push_back(c.fitted_force_N[j] - c.measured_force_N[j]);
    }
    residuals.series.push_back(s);
  }
  plots.Plot("plots/residuals.svg", residuals);
}

std::string Rounded(double value) {
  char buffer[64];
  std::snprintf(buffer, sizeof buffer, "%.6g", value);
  return buffer;
}

DataSection FitData(const ExperimentConfig& config) {
  if (config.data.is_null()) throw InputError("data: required for kind \"fit\" (data.files lists the measurement CSVs)");
  return ParseDataSection(config.data, "data");
}

}  // namespace

void ValidateFitJob(const ExperimentConfig& config) {
  (void)ParseFitSpec(config);
  (void)FitData(config);
}

int RunFitJob(const ExperimentConfig& config, const RunContext& context) {
  FitSpec spec = ParseFitSpec(config);
  const DataSection data = FitData(config);
  spec.options.threads = context.threads;
  const Device device = config.MakeDevice();

  const std::vector<PreprocessedLoop> loops = LoadMeasuredLoops(data, context.threads);
  std::vector<FitCondition> conditions;
  std::vector<std::string> data_warnings;
  for (const PreprocessedLoop& loop : loops) {
    conditions.push_back(MakeFitCondition(loop, spec.weights));
    data_warnings.insert(data_warnings.end(), loop.warnings.begin(), loop.warnings.end());
  }

  StagedOutput staged(context.out_dir);
  const OutputDirectory& out = staged.staging();
  PlotCollector plots(out, config.output.plots);
  {
    // Progress on stderr: one message per Ceres iteration (start, iteration, cost).
    ProgressReporter progress("fit", static_cast<std::size_t>(spec.options.multistart), context.progress);
    spec.options.on_start_finished = [&](int) { progress.Advance(); };
    spec.options.on_iteration = [&](int start, int iteration, double cost) {
      progress.Message("fit start " + std::to_string(start + 1) + "/" + std::to_string(spec.options.multistart) +
                       ": iteration " + std::to_string(iteration) + ", cost " + Rounded(cost));
    };
    const FitResult result = FitParameters(spec.model, spec.free, conditions, spec.options);
    progress.Finish();

    nlohmann::json fit = FitResultToJson(result);
    fit["model"] = ToString(config.model);
    fit["device"] = device.Description();
    fit["weights"] = ToString(spec.weights);
    fit["loss"] = ToString(spec.options.loss);
    fit["loss_scale_N"] = spec.options.loss_scale_N;
    fit["excitation"] = ToString(spec.options.residuals.excitation);
    fit["force_offset"] = spec.options.residuals.fit_force_offset ? "per_condition" : "none";
    fit["data_files"] = data.files;
    fit["metric_definitions"] = MetricDefinitions();
    out.WriteJson("fit.json", fit);
    out.WriteTable("characteristics.csv", CharacteristicsComparison(result));
    out.WriteTable("loops.csv", LoopsTable(result, conditions));
    Plots(result, plots, device.Description());

    std::vector<std::string> warnings = data_warnings;
    warnings.insert(warnings.end(), result.warnings.begin(), result.warnings.end());
    nlohmann::json parameters = nlohmann::json::object();
    for (const ParameterEstimate& p : result.parameters)
      parameters[p.name] = {{"value", p.value}, {"std_error", p.has_std_error ? nlohmann::json(p.std_error) : nullptr},
                            {"at_bound", p.at_bound}};
    const int exit_code = result.converged ? kExitOk : kExitNotConverged;
    nlohmann::json summary = {{"kind", "fit"},
                              {"name", config.name},
                              {"status", result.converged ? "ok" : "not_converged"},
                              {"exit_code", exit_code},
                              {"device", device.Description()},
                              {"conditions", conditions.size()},
                              {"termination", result.termination},
                              {"iterations", result.iterations},
                              {"cost", std::isfinite(result.cost) ? nlohmann::json(result.cost) : nullptr},
                              {"rms_residual_N", std::isfinite(result.rms_residual_N) ? nlohmann::json(result.rms_residual_N) : nullptr},
                              {"fit_quality", result.poor_fit ? "poor" : "good"},
                              {"identifiable", result.identifiability.identifiable},
                              {"parameters", parameters},
                              {"simulations", result.simulations},
                              {"simulation_failures", result.simulation_failures},
                              {"jacobian", result.jacobian},
                              {"metric_definitions", MetricDefinitions()},
                              {"warnings", warnings},
                              {"plot_warnings", plots.warnings()},
                              {"plots", plots.written()}};
    out.WriteJson("summary.json", summary);
    nlohmann::json resolved = config.Resolved();
    resolved["data"] = ToJson(data);
    resolved["fit"] = ToJson(spec);
    WriteRunRecords(out, context, resolved, data.files, spec.options.seed);
    staged.Commit();

    for (const auto& w : warnings) std::cerr << "warning: " << w << "\n";
    for (const auto& w : plots.warnings()) std::cerr << "warning: " << w << "\n";
    std::ostream& log = LogStream(context);
    log << result.BriefReport();
    log << "  fit quality: " << (result.poor_fit ? "poor" : "good") << ", " << warnings.size() << " warnings\n";
    log << "  results: " << (context.out_dir / "fit.json").string() << "\n";
    if (!plots.written().empty()) log << "  plots:   " << (context.out_dir / "plots").string() << "/\n";
    log << "  summary: " << (context.out_dir / "summary.json").string() << "\n";
    return exit_code;
  }
}

}  // namespace pneushield
