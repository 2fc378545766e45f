// `pneushield simulate`: periodic steady-state loops at the configured conditions (loop CSVs, metrics,
// plots) and, with simulate.measurement (or --measurement-csv), synthetic test-rig records written as
// a lab would: start-up from rest, fixed sample rate, mm and kN with a header, seeded sensor noise and
// drift. Exit code 0, or 2 when a loop did not converge.
#include <gsl/gsl_randist.h>
#include <gsl/gsl_rng.h>

#include <cmath>
#include <cstdio>
#include <iostream>
#include <memory>

#include "pneushield/app/characteristics_table.hpp"
#include "pneushield/app/config_keys.hpp"
#include "pneushield/app/jobs.hpp"
#include "pneushield/config/json_reader.hpp"
#include "pneushield/config/key_table.hpp"
#include "pneushield/core/error.hpp"
#include "pneushield/report/plot.hpp"

namespace pneushield {
namespace {

struct MeasurementOptions {
  bool enabled = false;
  double sample_rate_Hz = 1000.0;
  double cycles = 12.0;                 // record length in stroke periods, from rest
  double min_duration_s = 0.0;          // records at least this long (low frequencies)
  double force_noise_N = 0.0;           // Gaussian sensor noise, standard deviation
  double displacement_noise_m = 0.0;
  double force_drift_N_per_s = 0.0;     // linear sensor drift
  double displacement_drift_m_per_s = 0.0;
  std::uint64_t seed = 1;
  std::string displacement_unit = "mm";
  std::string force_unit = "kN";
  std::string file_prefix;
};

const KeyTable<MeasurementOptions>& MeasurementKeys() {
  using S = MeasurementOptions;
  static const KeyTable<S> table(
      "simulate.measurement",
      {BoolKey("enabled", &S::enabled, "write synthetic rig records").Default("true when the block is given"),
       NumberKey("sample_rate_Hz", &S::sample_rate_Hz, "Hz", Positive(), "fixed sample rate of the records"),
       NumberKey("cycles", &S::cycles, "–", Within(2.0, 1e4, false, false),
                 "record length in stroke periods from rest (start-up transient included)"),
       NumberKey("min_duration_s", &S::min_duration_s, "s", AnyValue(), "records at least this long (low frequencies)"),
       NumberKey("force_noise_N", &S::force_noise_N, "N", AtLeast(0.0),
                 "Gaussian sensor noise, standard deviation (GSL MT19937 + ziggurat)"),
       NumberKey("displacement_noise_m", &S::displacement_noise_m, "m", AtLeast(0.0),
                 "Gaussian sensor noise, standard deviation"),
       NumberKey("force_drift_N_per_s", &S::force_drift_N_per_s, "N/s", AnyValue(), "linear sensor drift"),
       NumberKey("displacement_drift_m_per_s", &S::displacement_drift_m_per_s, "m/s", AnyValue(), "linear sensor drift"),
       SeedKey("seed", &S::seed, "noise stream; condition i uses its own stream of this seed"),
       StringKey("displacement_unit", &S::displacement_unit, {"m", "mm", "um"}, "must be one of m, mm, um",
                 "unit of the displacement column"),
       StringKey("force_unit", &S::force_unit, {"N", "kN"}, "must be N or kN", "unit of the force column"),
       StringKey("file_prefix", &S::file_prefix, {}, "", "record names `<prefix><X>mm_<f>Hz.csv`")});
  return table;
}

MeasurementOptions ParseMeasurement(const nlohmann::json& simulate_section) {
  MeasurementOptions m;
  if (simulate_section.is_null()) return m;
  ObjectReader s(simulate_section, "simulate");
  if (auto r = s.Object("measurement")) {
    m.enabled = true;  // giving the block asks for records
    m = MeasurementKeys().Parse(*r, m);
  }
  s.Finish({"measurement"});
  return m;
}

nlohmann::json ToJson(const MeasurementOptions& m) { return MeasurementKeys().ToJson(m); }

struct RngDeleter {
  void operator()(gsl_rng* rng) const { gsl_rng_free(rng); }
};

// One synthetic record; returns the file name written.
std::string WriteMeasurement(const OutputDirectory& out, const Device& device, const ExperimentConfig& config,
                             const MeasurementOptions& m, double frequency_Hz, double amplitude,
                             std::uint64_t condition_index) {
  const double duration = std::max(m.cycles / frequency_Hz, m.min_duration_s);
  const auto count = static_cast<std::size_t>(std::floor(duration * m.sample_rate_Hz)) + 1;
  std::vector<double> times(count);
  for (std::size_t k = 0; k < count; ++k) times[k] = static_cast<double>(k) / m.sample_rate_Hz;
  const SinusoidalStroke stroke(amplitude, frequency_Hz);
  const TimeResponse response = device.Simulate(stroke, times, config.solver);
  if (!response.ok())
    throw NumericalError("simulate: record at " + FormatNumber(frequency_Hz) + " Hz, " + FormatNumber(amplitude) +
                         " m failed: " + response.message);
  // GSL's MT19937 and ziggurat Gaussian give the same stream on every platform.
  std::unique_ptr<gsl_rng, RngDeleter> rng(gsl_rng_alloc(gsl_rng_mt19937));
  gsl_rng_set(rng.get(), static_cast<unsigned long>(m.seed * 1000003ULL + condition_index));
  const double x_scale = m.displacement_unit == "mm" ? 1e3 : m.displacement_unit == "um" ? 1e6 : 1.0;
  const double f_scale = m.force_unit == "kN" ? 1e-3 : 1.0;
  std::string text;
  text += "# synthetic test-rig record generated by pneushield simulate (" + device.Description() + ")\n";
  text += "# nominal stroke " + FormatNumber(amplitude) + " m at " + FormatNumber(frequency_Hz) + " Hz, " +
          FormatNumber(m.sample_rate_Hz) + " Hz sampling, from rest; force noise sd " + FormatNumber(m.force_noise_N) +
          " N, seed " + std::to_string(m.seed) + "\n";
  text += "time [s],displacement [" + m.displacement_unit + "],force [" + m.force_unit + "]\n";
  char line[160];
  for (std::size_t k = 0; k < count; ++k) {
    const double t = times[k];
    const double x = response.displacement[k] + m.displacement_drift_m_per_s * t +
                     (m.displacement_noise_m > 0 ? gsl_ran_gaussian_ziggurat(rng.get(), m.displacement_noise_m) : 0.0);
    const double f = response.force[k] + m.force_drift_N_per_s * t +
                     (m.force_noise_N > 0 ? gsl_ran_gaussian_ziggurat(rng.get(), m.force_noise_N) : 0.0);
    // A lab logger's resolution: 0.01 um and 0.1 N.
    std::snprintf(line, sizeof line, "%.4f,%.*f,%.*f\n", t, m.displacement_unit == "mm" ? 5 : m.displacement_unit == "um" ? 2 : 8,
                  x * x_scale, m.force_unit == "kN" ? 4 : 1, f * f_scale);
    text += line;
  }
  char name[200];
  std::snprintf(name, sizeof name, "measurements/%s%gmm_%gHz.csv", m.file_prefix.c_str(), amplitude * 1e3, frequency_Hz);
  out.WriteText(name, text);
  return name;
}

// The simulate section and its rules against the common sections (what ValidateSimulateJob checks).
MeasurementOptions SimulateMeasurement(const ExperimentConfig& config) {
  const MeasurementOptions measurement = ParseMeasurement(config.simulate);
  if (measurement.enabled && config.excitation.mode == ExcitationMode::kYaw)
    throw InputError("simulate.measurement: measurement records are written for longitudinal strokes only");
  return measurement;
}

}  // namespace

std::vector<KeySectionDoc> SimulateKeyDocs() { return {MeasurementKeys().Docs()}; }

int RunSimulateJob(const ExperimentConfig& config, const RunContext& context) {
  const MeasurementOptions measurement = SimulateMeasurement(config);
  const ExcitationMode mode = config.excitation.mode;
  StagedOutput staged(context.out_dir);
  const OutputDirectory& out = staged.staging();
  PlotCollector plots(out, config.output.plots);
  const Device device = config.MakeDevice();
  const std::size_t total = config.excitation.frequencies_Hz.size() * config.excitation.amplitudes.size();
  ProgressReporter progress("simulate", total * (measurement.enabled ? 2 : 1), context.progress);

  CharacterizationOptions options;
  options.solver = config.solver;
  options.threads = context.threads;
  options.keep_loops = true;
  const CharacterizationResult result = Characterize(device, config.excitation.frequencies_Hz,
                                                     config.excitation.amplitudes, options, [&]() { progress.Advance(); });
  out.WriteTable("characteristics.csv", CharacteristicsTable(result, mode));
  for (const auto& c : result.conditions) {
    if (!c.response.ok()) continue;
    out.WriteTable(LoopFileName(c.frequency_Hz, c.amplitude, mode), LoopTable(c.response, mode));
    PlotSpec spec = LoopPlot("Loop at " + FormatNumber(c.frequency_Hz) + " Hz, " + AmplitudeLabel(c.amplitude, mode), mode);
    spec.series.push_back(LoopSeries(device.Description(), c.response.loop.displacement, c.response.loop.force, mode));
    plots.Plot("plots/loop_" + FormatNumber(c.frequency_Hz) + "Hz_" + FormatNumber(c.amplitude) + ".svg", spec);
  }

  std::vector<std::string> records(result.conditions.size());
  if (measurement.enabled) {
    ParallelFor(static_cast<int>(result.conditions.size()), context.threads, [&](int i) {
      const auto& c = result.conditions[static_cast<std::size_t>(i)];
      records[static_cast<std::size_t>(i)] =
          WriteMeasurement(out, device, config, measurement, c.frequency_Hz, c.amplitude, static_cast<std::uint64_t>(i));
      progress.Advance();
    });
  }
  progress.Finish();

  nlohmann::json failures = nlohmann::json::array();
  for (const auto& c : result.conditions)
    if (!c.response.ok())
      failures.push_back({{"frequency_Hz", c.frequency_Hz}, {"amplitude", c.amplitude},
                          {"status", ToString(c.response.status)}, {"message", c.response.message}});
  nlohmann::json summary = {{"kind", "simulate"},
                            {"name", config.name},
                            {"device", device.Description()},
                            {"metric_definitions", MetricDefinitions()},
                            {"conditions", result.conditions.size()},
                            {"failures", failures},
                            {"periods_integrated", {{"total", result.periods_integrated}, {"mean_per_loop", result.mean_periods_per_loop()}}},
                            {"plots", plots.written()},
                            {"warnings", plots.warnings()},
                            {"status", result.failures ? "not_converged" : "ok"}};
  if (measurement.enabled) {
    summary["measurement_records"] = records;
    summary["measurement"] = ToJson(measurement);
    summary["synthetic"] = true;
  }
  out.WriteJson("summary.json", summary);
  nlohmann::json resolved = config.Resolved();
  resolved["simulate"] = {{"measurement", ToJson(measurement)}};
  WriteRunRecords(out, context, resolved, {}, measurement.enabled ? std::optional<std::uint64_t>(measurement.seed) : std::nullopt);
  staged.Commit();

  for (const auto& w : plots.warnings()) std::cerr << "warning: " << w << "\n";
  std::ostream& log = LogStream(context);
  log << "simulate: " << result.conditions.size() << " loops (" << result.failures << " not converged)\n";
  log << "  loops:   " << (context.out_dir / "loops").string() << "/\n";
  if (measurement.enabled) log << "  records: " << (context.out_dir / "measurements").string() << "/ (synthetic)\n";
  log << "  summary: " << (context.out_dir / "summary.json").string() << "\n";
  return result.failures ? kExitNotConverged : kExitOk;
}

void ValidateSimulateJob(const ExperimentConfig& config) { (void)SimulateMeasurement(config); }

}  // namespace pneushield
