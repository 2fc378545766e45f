// `pneushield ride`: Sperling (GB/T 5599 5-s windows, spectral form) and RMS of measured car-body
// accelerations. Longitudinal channels get RMS only. Exit 0, or 1 for unreadable input.
#include "pneushield/app/ride_command.hpp"

#include <algorithm>
#include <cmath>
#include <iostream>
#include <limits>

#include "pneushield/config/json_reader.hpp"
#include "pneushield/core/error.hpp"
#include "pneushield/io/acceleration_csv.hpp"
#include "pneushield/report/plot.hpp"
#include "pneushield/vehicle/ride_index.hpp"

namespace pneushield {
namespace {

using vehicle::RideDirection;

constexpr double kWindowS = 5.0;         // GB/T 5599-2019 samples
constexpr double kWelchSegmentS = 5.0;   // same resolution (0.2 Hz) as the windows
constexpr double kWelchOverlap = 0.5;
constexpr double kSperlingTopHz = 40.0;

// GB 5599 grades of the Sperling index (passenger cars): < 2.5 excellent, <= 2.75 good, <= 3.0 qualified.
std::string Grade(double w) {
  if (!std::isfinite(w)) return "";
  if (w < 2.5) return "excellent";
  if (w <= 2.75) return "good";
  if (w <= 3.0) return "qualified";
  return "not qualified";
}

TableCell NumberOrEmpty(double v) { return std::isfinite(v) ? TableCell(v) : TableCell(std::string()); }

PlotSeries Level(const std::string& title, double level, double t_end, int color) {
  PlotSeries s;
  s.title = title;
  s.x = {0.0, t_end};
  s.y = {level, level};
  s.style_index = color;
  return s;
}

}  // namespace

int RunRideCommand(const std::vector<std::filesystem::path>& files, const nlohmann::json& data_section,
                   const RunContext& context, const nlohmann::json& output_section) {
  if (files.empty()) throw InputError("ride: give one or more acceleration CSV files");
  const AccelerationReadOptions options = ParseAccelerationDataSection(data_section, "data");
  ObjectReader output(output_section, "output");
  const bool plots_enabled = output.Bool("plots", true);
  output.Finish({"plots"});
  std::vector<AccelerationRecord> records;
  std::vector<std::string> file_names;
  for (const auto& file : files) {
    const std::string absolute = std::filesystem::absolute(file).lexically_normal().string();
    records.push_back(ReadAccelerationCsv(file.string(), options));
    file_names.push_back(absolute);
    const AccelerationRecord& r = records.back();
    const double duration = r.time_s.back() - r.time_s.front() + 1.0 / r.sample_rate_Hz;
    if (std::lround(kWindowS * r.sample_rate_Hz) > static_cast<long>(r.time_s.size()))
      throw InputError(file.string() + ": the record lasts " + FormatSignificant(duration, 4) + " s, shorter than one " +
                       FormatNumber(kWindowS) + "-s window");
    if (r.sample_rate_Hz < 2.0 * kSperlingTopHz)
      records.back().warnings.push_back(file.string() + ": sample rate " + FormatSignificant(r.sample_rate_Hz, 4) +
                                        " Hz: Sperling integrates only up to the Nyquist frequency " +
                                        FormatSignificant(r.sample_rate_Hz / 2, 4) + " Hz, not 40 Hz");
  }

  StagedOutput staged(context.out_dir);
  const OutputDirectory& out = staged.staging();
  PlotCollector plots(out, plots_enabled);
  Table windows_table, summary_table, spectra_table;
  windows_table.columns = {"source_file", "channel", "direction", "window", "start_s", "sperling_W", "rms_m_s2"};
  summary_table.columns = {"source_file", "channel", "direction", "windows", "sperling_max", "sperling_mean",
                           "rms_max_m_s2", "grade", "sample_rate_Hz", "comfort_a95_m_s2"};
  Table comfort_table;
  comfort_table.columns = {"source_file", "x_channel", "y_channel", "z_channel", "a_xp95_m_s2", "a_yp95_m_s2",
                           "a_zp95_m_s2", "n_mv"};
  spectra_table.columns = {"source_file", "channel", "direction", "f_Hz", "psd_m2_s4_per_Hz"};
  nlohmann::json file_summaries = nlohmann::json::array();
  std::vector<std::string> warnings;
  const double nan = std::numeric_limits<double>::quiet_NaN();

  for (std::size_t f = 0; f < records.size(); ++f) {
    const AccelerationRecord& r = records[f];
    const std::string source = files[f].filename().string();
    const std::string stem = files[f].stem().string();
    for (const auto& w : r.warnings) warnings.push_back(w);
    const double duration = static_cast<double>(r.time_s.size()) / r.sample_rate_Hz;
    PlotSpec sperling_plot{source + ": Sperling index per " + FormatNumber(kWindowS) + "-s window", "time [s]", "W", false,
                           false, {}};
    PlotSpec spectra_plot{source + ": acceleration spectra (Welch, " + FormatNumber(kWelchSegmentS) + "-s Hann segments)",
                          "f [Hz]", "PSD [(m/s^2)^2/Hz]", true, true, {}};
    nlohmann::json channels = nlohmann::json::array();
    // EN 12299: the first channel of each direction enters N_MV.
    double p95[3] = {nan, nan, nan};
    std::string p95_channel[3];
    for (const AccelerationChannel& ch : r.channels) {
      const std::string direction = vehicle::ToString(ch.direction);
      const auto windows = vehicle::WindowedRide(ch.values_m_s2, r.sample_rate_Hz, ch.direction, kWindowS);
      double w_max = nan, w_sum = 0.0, rms_max = 0.0;
      PlotSeries series;
      series.title = ch.name + " (" + direction + ")";
      series.style = PlotSeries::Style::kLinesPoints;
      for (std::size_t i = 0; i < windows.size(); ++i) {
        const auto& w = windows[i];
        windows_table.AddRow({source, ch.name, direction, static_cast<double>(i + 1), w.start_s, NumberOrEmpty(w.sperling), w.rms});
        rms_max = std::max(rms_max, w.rms);
        if (std::isfinite(w.sperling)) {
          w_max = std::isfinite(w_max) ? std::max(w_max, w.sperling) : w.sperling;
          w_sum += w.sperling;
          series.x.push_back(w.start_s + 0.5 * kWindowS);
          series.y.push_back(w.sperling);
        }
      }
      const bool has_sperling = ch.direction != RideDirection::kLongitudinal;
      const double w_mean = has_sperling ? w_sum / static_cast<double>(windows.size()) : nan;
      const double a95 = vehicle::Percentile(
          vehicle::WeightedWindowRms(ch.values_m_s2, r.sample_rate_Hz, vehicle::ComfortWeightingFor(ch.direction), kWindowS),
          95.0);
      const int axis = ch.direction == RideDirection::kLongitudinal ? 0 : ch.direction == RideDirection::kLateral ? 1 : 2;
      if (p95_channel[axis].empty()) {
        p95[axis] = a95;
        p95_channel[axis] = ch.name;
      }
      summary_table.AddRow({source, ch.name, direction, static_cast<double>(windows.size()), NumberOrEmpty(w_max),
                            NumberOrEmpty(w_mean), rms_max, Grade(w_max), r.sample_rate_Hz, a95});
      if (has_sperling) sperling_plot.series.push_back(series);

      const vehicle::Spectrum welch = vehicle::Welch(ch.values_m_s2, r.sample_rate_Hz, kWelchSegmentS, kWelchOverlap);
      PlotSeries psd;
      psd.title = ch.name + " (" + direction + ")";
      for (std::size_t k = 0; k < welch.f_Hz.size(); ++k) {
        spectra_table.AddRow({source, ch.name, direction, welch.f_Hz[k], welch.psd[k]});
        if (k > 0 && welch.psd[k] > 0.0) {
          psd.x.push_back(welch.f_Hz[k]);
          psd.y.push_back(welch.psd[k]);
        }
      }
      spectra_plot.series.push_back(psd);
      channels.push_back({{"name", ch.name},
                          {"column", ch.column},
                          {"direction", direction},
                          {"unit", ch.unit},
                          {"windows", windows.size()},
                          {"sperling_max", has_sperling ? nlohmann::json(w_max) : nlohmann::json(nullptr)},
                          {"sperling_mean", has_sperling ? nlohmann::json(w_mean) : nlohmann::json(nullptr)},
                          {"grade", Grade(w_max)},
                          {"rms_max_m_s2", rms_max},
                          {"comfort_a95_m_s2", a95}});
    }
    nlohmann::json n_mv = nullptr;
    if (!p95_channel[0].empty() && !p95_channel[1].empty() && !p95_channel[2].empty()) {
      n_mv = vehicle::MeanComfortNmv(p95[0], p95[1], p95[2]);
      comfort_table.AddRow({source, p95_channel[0], p95_channel[1], p95_channel[2], p95[0], p95[1], p95[2],
                            n_mv.get<double>()});
    }
    if (!sperling_plot.series.empty()) {
      sperling_plot.series.push_back(Level("2.5 excellent", 2.5, duration, 2));
      sperling_plot.series.push_back(Level("2.75 good", 2.75, duration, 4));
      sperling_plot.series.push_back(Level("3.0 qualified", 3.0, duration, 1));
      plots.Plot("plots/" + stem + "_sperling.svg", sperling_plot);
    }
    plots.Plot("plots/" + stem + "_spectra.svg", spectra_plot);
    file_summaries.push_back({{"file", file_names[f]},
                              {"sample_rate_Hz", r.sample_rate_Hz},
                              {"duration_s", duration},
                              {"channels", channels},
                              {"n_mv", n_mv},
                              {"warnings", r.warnings}});
  }
  out.WriteTable("ride.csv", windows_table);
  out.WriteTable("ride_summary.csv", summary_table);
  out.WriteTable("spectra.csv", spectra_table);
  if (!comfort_table.rows.empty()) out.WriteTable("comfort.csv", comfort_table);

  const nlohmann::json definitions = {
      {"sperling_W", "[integral_0.5^40 Hz B(f)^2 2 G(f) 1e4 df]^(1/6.67), G the one-sided periodogram (Hann, mean "
                     "removed) of a 5-s window, B the Sperling weighting (vertical B_s, lateral 1.25 B_s; README 'Ride indices of "
                     "measured car-body accelerations')"},
      {"rms_m_s2", "RMS of the mean-removed samples of a 5-s window"},
      {"grade", "of sperling_max: < 2.5 excellent, <= 2.75 good, <= 3.0 qualified (GB 5599)"},
      {"spectra", "Welch, 5-s Hann segments, 50 % overlap, one-sided, integrates to the mean square"},
      {"comfort_a95_m_s2", "95th percentile over the record of the 5-s RMS of the EN 12299 weighted acceleration "
                           "(Wb vertical, Wd lateral and longitudinal)"},
      {"n_mv", "EN 12299 mean comfort 6 sqrt(a_XP95^2 + a_YP95^2 + a_ZP95^2), over the whole record, when it has "
               "a channel in each direction (comfort.csv)"}};
  nlohmann::json summary = {{"kind", "ride"},
                            {"window_s", kWindowS},
                            {"definitions", definitions},
                            {"files", file_summaries},
                            {"file_count", records.size()},
                            {"warnings", warnings},
                            {"plot_warnings", plots.warnings()},
                            {"plots", plots.written()},
                            {"status", "ok"}};
  out.WriteJson("summary.json", summary);
  const nlohmann::json resolved = {
      {"command", "ride"}, {"files", file_names}, {"data", ToJson(options)}, {"output", {{"plots", plots_enabled}}}};
  WriteRunRecords(out, context, resolved, file_names);
  staged.Commit();

  for (const auto& w : warnings) std::cerr << "warning: " << w << "\n";
  for (const auto& w : plots.warnings()) std::cerr << "warning: " << w << "\n";
  std::ostream& log = LogStream(context);
  log << "ride: " << records.size() << " files, " << summary_table.rows.size() << " channels\n";
  log << "  results: " << (context.out_dir / "ride_summary.csv").string() << "\n";
  if (!plots.written().empty()) log << "  plots:   " << (context.out_dir / "plots").string() << "/\n";
  log << "  summary: " << (context.out_dir / "summary.json").string() << "\n";
  return kExitOk;
}

}  // namespace pneushield
