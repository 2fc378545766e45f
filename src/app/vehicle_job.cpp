// `pneushield vehicle`: the train of the README's "Vehicle" section carrying the windshield (or the traditional one, or
// inter-car dampers): eigen analysis, frequency-domain and time-domain ride, per variant and speed.
// Exit 0, or 2 when a time-domain run diverged or failed (its rows are missing, summary.json names it).
#include "pneushield/app/jobs.hpp"
#include "pneushield/core/error.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <iostream>
#include <limits>
#include <map>
#include <optional>

#include "pneushield/config/json_reader.hpp"
#include "pneushield/report/plot.hpp"
#include "pneushield/sim/characterize.hpp"
#include "pneushield/vehicle/ride_index.hpp"
#include "pneushield/vehicle/time_domain.hpp"
#include "pneushield/vehicle/track.hpp"
#include "pneushield/vehicle/train.hpp"
#include "pneushield/vehicle/train_config.hpp"
#include "vehicle_job_analyses.hpp"

namespace pneushield {


namespace {

using vehicle::RideDirection;

constexpr double kKmh = 1.0 / 3.6;  // m/s per km/h

struct AnalysisSpec {
  std::vector<double> speeds_km_h = {300.0};
  struct Eigen {
    bool enabled = true;
    double critical_speed_max_km_h = 600.0;
  } eigen;
  struct FrequencyDomain {
    bool enabled = true;
    double f_min_Hz = 0.1, f_max_Hz = 40.0, df_Hz = 0.0025;
    std::optional<double> windshield_amplitude_m;
  } frequency_domain;
  struct TimeDomain {
    bool enabled = true;
    double duration_s = 60.0, sample_rate_Hz = 200.0, warmup_s = 5.0;
    std::optional<std::uint64_t> seed;  // empty: vehicle.track.seed
    bool histories = true;              // time_history_*.csv of motor-car floor and subunits
    double rtol = 1e-5;
  } time_domain;
};

AnalysisSpec ParseAnalysis(const nlohmann::json& section) {
  AnalysisSpec a;
  if (section.is_null()) return a;
  ObjectReader r(section, "analysis");
  a.speeds_km_h = r.NumberArray("speeds_km_h", a.speeds_km_h);
  if (a.speeds_km_h.empty()) r.Fail("speeds_km_h", r.Raw("speeds_km_h"), "must list at least one speed");
  for (double v : a.speeds_km_h)
    if (!(v > 0.0) || !std::isfinite(v)) r.Fail("speeds_km_h", r.Raw("speeds_km_h"), "speeds must be positive");
  if (auto e = r.Object("eigen")) {
    a.eigen.enabled = e->Bool("enabled", a.eigen.enabled);
    a.eigen.critical_speed_max_km_h = e->Number("critical_speed_max_km_h", a.eigen.critical_speed_max_km_h);
    e->Finish({"enabled", "critical_speed_max_km_h"});
    if (!(a.eigen.critical_speed_max_km_h > 72.0))
      e->Fail("critical_speed_max_km_h", a.eigen.critical_speed_max_km_h, "must exceed the scan's start, 72 km/h");
  }
  if (auto f = r.Object("frequency_domain")) {
    auto& fd = a.frequency_domain;
    fd.enabled = f->Bool("enabled", fd.enabled);
    fd.f_min_Hz = f->Number("f_min_Hz", fd.f_min_Hz);
    fd.f_max_Hz = f->Number("f_max_Hz", fd.f_max_Hz);
    fd.df_Hz = f->Number("df_Hz", fd.df_Hz);
    if (f->Has("windshield_amplitude_m") && !f->Raw("windshield_amplitude_m").is_null()) {
      fd.windshield_amplitude_m = f->Number("windshield_amplitude_m", 0.0);
      f->RequirePositive("windshield_amplitude_m", *fd.windshield_amplitude_m);
    }
    f->Finish({"enabled", "f_min_Hz", "f_max_Hz", "df_Hz", "windshield_amplitude_m"});
    f->RequirePositive("f_min_Hz", fd.f_min_Hz);
    f->RequirePositive("df_Hz", fd.df_Hz);
    if (!(fd.f_max_Hz > fd.f_min_Hz)) f->Fail("f_max_Hz", fd.f_max_Hz, "must exceed f_min_Hz");
    if ((fd.f_max_Hz - fd.f_min_Hz) / fd.df_Hz > 2e6) f->Fail("df_Hz", fd.df_Hz, "more than 2e6 grid points");
  }
  if (auto t = r.Object("time_domain")) {
    auto& td = a.time_domain;
    td.enabled = t->Bool("enabled", td.enabled);
    td.duration_s = t->Number("duration_s", td.duration_s);
    td.sample_rate_Hz = t->Number("sample_rate_Hz", td.sample_rate_Hz);
    td.warmup_s = t->Number("warmup_s", td.warmup_s);
    if (t->Has("seed") && !t->Raw("seed").is_null()) {
      const auto& s = t->Raw("seed");
      if (!s.is_number_unsigned()) t->Fail("seed", s, "must be a non-negative integer");
      td.seed = s.get<std::uint64_t>();
    }
    td.histories = t->Bool("histories", td.histories);
    td.rtol = t->Number("rtol", td.rtol);
    t->Finish({"enabled", "duration_s", "sample_rate_Hz", "warmup_s", "seed", "histories", "rtol"});
    if (!(td.duration_s >= 5.0)) t->Fail("duration_s", td.duration_s, "must be at least one 5-s window");
    if (!(td.sample_rate_Hz > 80.0))
      t->Fail("sample_rate_Hz", td.sample_rate_Hz, "must exceed 80 Hz (Sperling's band reaches 40 Hz)");
    if (!(td.warmup_s >= 0.0)) t->Fail("warmup_s", td.warmup_s, "must be >= 0");
    t->RequireRange("rtol", td.rtol, 0.0, 1e-2, true, false);
  }
  r.Finish({"speeds_km_h", "eigen", "frequency_domain", "time_domain"});
  return a;
}

nlohmann::json ToJson(const AnalysisSpec& a) {
  nlohmann::json fd = {{"enabled", a.frequency_domain.enabled},
                       {"f_min_Hz", a.frequency_domain.f_min_Hz},
                       {"f_max_Hz", a.frequency_domain.f_max_Hz},
                       {"df_Hz", a.frequency_domain.df_Hz},
                       {"windshield_amplitude_m", nullptr}};
  if (a.frequency_domain.windshield_amplitude_m) fd["windshield_amplitude_m"] = *a.frequency_domain.windshield_amplitude_m;
  nlohmann::json td = {{"enabled", a.time_domain.enabled},       {"duration_s", a.time_domain.duration_s},
                       {"sample_rate_Hz", a.time_domain.sample_rate_Hz}, {"warmup_s", a.time_domain.warmup_s},
                       {"seed", nullptr},                          {"histories", a.time_domain.histories},
                       {"rtol", a.time_domain.rtol}};
  if (a.time_domain.seed) td["seed"] = *a.time_domain.seed;
  return {{"speeds_km_h", a.speeds_km_h},
          {"eigen", {{"enabled", a.eigen.enabled}, {"critical_speed_max_km_h", a.eigen.critical_speed_max_km_h}}},
          {"frequency_domain", fd},
          {"time_domain", td}};
}

std::string Slug(const std::string& label) {
  std::string out;
  for (char ch : label) {
    if (std::isalnum(static_cast<unsigned char>(ch))) out += static_cast<char>(std::tolower(static_cast<unsigned char>(ch)));
    else if (!out.empty() && out.back() != '-') out += '-';
  }
  while (!out.empty() && out.back() == '-') out.pop_back();
  return out.empty() ? "variant" : out;
}

struct VariantSetup {
  std::string label;   // "" without variants
  std::string folder;  // "" without variants, else slug + "/"
  ExperimentConfig config;
  vehicle::TrainParams train;
  vehicle::TrackSection track;
  AnalysisSpec analysis;
};

VariantSetup ParseVariant(const ExperimentConfig& merged, const std::string& label) {
  VariantSetup v;
  v.label = label;
  v.folder = label.empty() ? "" : Slug(label) + "/";
  v.config = merged;
  v.train = vehicle::ParseTrainParams(merged.vehicle.is_null() ? nlohmann::json::object() : merged.vehicle, "vehicle");
  v.track = vehicle::ParseTrackSection(v.train.track, "vehicle.track");
  v.analysis = ParseAnalysis(merged.analysis);
  return v;
}

std::vector<VariantSetup> ParseVariants(const ExperimentConfig& config) {
  std::vector<VariantSetup> out;
  if (config.variants.empty()) {
    out.push_back(ParseVariant(config, ""));
    return out;
  }
  std::vector<std::string> seen;
  for (std::size_t i = 0; i < config.variants.size(); ++i) {
    const Variant& v = config.variants[i];
    const std::string where = "variants[" + std::to_string(i) + "] (" + v.label + ")";
    if (std::find(seen.begin(), seen.end(), Slug(v.label)) != seen.end())
      throw InputError(where + ".label = \"" + v.label + "\": two variants share the folder " + Slug(v.label));
    seen.push_back(Slug(v.label));
    try {
      out.push_back(ParseVariant(ParseExperiment(VariantConfig(config, v), config.source), v.label));
    } catch (const InputError& error) {
      throw InputError(where + ": " + error.what());
    }
  }
  return out;
}

// Channels of the ride outputs.
struct RideChannel {
  std::string car, position, direction_name, channel;
  RideDirection direction;
};
std::vector<RideChannel> SperlingChannels(const std::vector<std::string>& cars) {
  std::vector<RideChannel> out;
  for (const auto& car : cars)
    for (const char* pos : {"centre", "bogie1", "bogie2"})
      for (int d = 0; d < 2; ++d) {
        const bool lat = d == 0;
        out.push_back({car, pos, lat ? "lateral" : "vertical",
                       car + ".floor_" + pos + (lat ? ".ay" : ".az"),
                       lat ? RideDirection::kLateral : RideDirection::kVertical});
      }
  return out;
}
struct RmsChannel {
  std::string car, quantity, channel;
};
std::vector<RmsChannel> RmsChannels(const std::vector<std::string>& cars) {
  std::vector<RmsChannel> out;
  for (const auto& car : cars) {
    for (const char* q : {"ax", "ay", "az"}) out.push_back({car, q, car + ".floor_centre." + q});
    for (const char* q : {"roll", "pitch", "yaw"}) out.push_back({car, q, car + ".carbody." + q});
  }
  return out;
}

struct CaseResult {
  int variant = 0;
  double speed_km_h = 0.0;
  bool td_ok = true;
  std::string td_message;
  double td_wall_s = 0.0;
  long td_steps = 0;
  // Per channel name: time-domain windowed Sperling (max, mean) and 5-s RMS max.
  std::map<std::string, double> td_sperling_max, td_sperling_mean, td_rms_max;
  std::map<std::string, vehicle::Spectrum> td_spectra;
  Table history;  // time histories (when asked)
  double max_stroke_m = 0.0;
  vehicle_job::EigenSummary eigen;
  vehicle_job::FrequencyDomainResult fd;
};

RideDirection DirectionOf(const std::string& channel) {
  const auto dot = channel.rfind('.');
  const std::string q = dot == std::string::npos ? channel : channel.substr(dot + 1);
  if (q == "ay" || q == "yaw" || q == "roll") return RideDirection::kLateral;
  if (q == "az" || q == "pitch") return RideDirection::kVertical;
  return RideDirection::kLongitudinal;
}

void RunTimeDomain(const VariantSetup& v, const vehicle::LinearTrainModel& model, CaseResult* out) {
  const auto& td = v.analysis.time_domain;
  const auto& fd = v.analysis.frequency_domain;
  const double speed = model.speed_m_s;
  vehicle::TrackSection track = v.track;
  if (td.seed) track.seed = *td.seed;
  const vehicle::TrackSpectrum spectrum = vehicle::MakeSpectrum(track);
  double x_min = 0.0, x_max = 0.0;
  for (const auto& in : model.inputs) {
    x_min = std::min(x_min, in.x_m);
    x_max = std::max(x_max, in.x_m);
  }
  const double length = speed * (td.warmup_s + td.duration_s) + (x_max - x_min) + 10.0;
  // The profile carries the analysis band (f_min..f_max at this speed), as the frequency domain sees it.
  const double kTwoPi = 2.0 * 3.14159265358979323846;
  const vehicle::TrackProfile profile(spectrum, track.components, length, kTwoPi * fd.f_min_Hz / speed,
                                      kTwoPi * fd.f_max_Hz / speed, track.seed);
  vehicle::TimeDomainOptions options;
  options.duration_s = td.duration_s;
  options.warmup_s = td.warmup_s;
  options.sample_rate_Hz = td.sample_rate_Hz;
  options.rtol = td.rtol;
  const auto start = std::chrono::steady_clock::now();
  const vehicle::TimeDomainResult r = vehicle::SimulateTimeDomain(model, vehicle::ProfileInputs(model, profile), options);
  out->td_wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  out->td_ok = r.ok;
  out->td_message = r.message;
  out->td_steps = r.statistics.steps;
  if (!r.ok) return;
  for (std::size_t c = 0; c < model.outputs.size(); ++c) {
    const std::string& name = model.outputs[c].name;
    if (name.find(".floor_") == std::string::npos && name.find(".carbody.") == std::string::npos &&
        name.find(".bogie") == std::string::npos && name.find(".ws") == std::string::npos)
      continue;
    if (model.outputs[c].unit == "m" || model.outputs[c].unit == "rad") continue;
    const RideDirection dir = DirectionOf(name);
    const auto windows = vehicle::WindowedRide(r.channels[c], td.sample_rate_Hz, dir, 5.0);
    double w_max = -std::numeric_limits<double>::infinity(), w_sum = 0.0, rms_max = 0.0;
    for (const auto& w : windows) {
      w_max = std::max(w_max, w.sperling);
      w_sum += w.sperling;
      rms_max = std::max(rms_max, w.rms);
    }
    out->td_sperling_max[name] = windows.empty() ? NAN : w_max;
    out->td_sperling_mean[name] = windows.empty() ? NAN : w_sum / static_cast<double>(windows.size());
    out->td_rms_max[name] = rms_max;
    out->td_spectra[name] = vehicle::Welch(r.channels[c], td.sample_rate_Hz, 10.0, 0.5);
  }
  for (const auto& s : r.subunits)
    for (double x : s.stroke_m) out->max_stroke_m = std::max(out->max_stroke_m, std::abs(x));
  if (!td.histories) return;
  std::vector<int> picked;
  Table& h = out->history;
  h.columns = {"time_s"};
  for (std::size_t c = 0; c < model.outputs.size(); ++c) {
    const std::string& name = model.outputs[c].name;
    if (name.size() > 1 && name[0] == 'M' && name.find(".floor_") != std::string::npos) {
      picked.push_back(static_cast<int>(c));
      h.columns.push_back(name + " [" + model.outputs[c].unit + "]");
    }
  }
  for (const auto& s : r.subunits)
    for (const char* q : {".stroke [m]", ".force [N]", ".pressure_a [Pa]", ".pressure_b [Pa]"}) h.columns.push_back(s.name + q);
  for (std::size_t i = 0; i < r.time_s.size(); ++i) {
    std::vector<TableCell> row = {r.time_s[i]};
    for (int c : picked) row.push_back(r.channels[static_cast<std::size_t>(c)][i]);
    for (const auto& s : r.subunits) {
      row.push_back(s.stroke_m[i]);
      row.push_back(s.force_N[i]);
      row.push_back(s.pressure_a_Pa[i]);
      row.push_back(s.pressure_b_Pa[i]);
    }
    h.AddRow(row);
  }
}

std::string SpeedTag(double speed_km_h) { return FormatNumber(speed_km_h) + "kmh"; }

double Lookup(const std::map<std::string, double>& m, const std::string& key) {
  const auto it = m.find(key);
  return it == m.end() ? NAN : it->second;
}

// Where the Sperling integrand B(f)^2 G(f) of a channel's spectrum peaks in 0.5-40 Hz: the band the index
// comes from. NaN when the channel has no spectrum.
double SperlingPeak(const std::map<std::string, vehicle::Spectrum>& spectra, const std::string& channel) {
  const auto it = spectra.find(channel);
  if (it == spectra.end()) return NAN;
  const RideDirection direction = DirectionOf(channel);
  double peak = -1.0, peak_f = NAN;
  for (std::size_t i = 0; i < it->second.f_Hz.size(); ++i) {
    const double f = it->second.f_Hz[i];
    if (f < 0.5 || f > 40.0) continue;
    const double weight = vehicle::SperlingWeight(direction, f);
    if (weight * weight * it->second.psd[i] > peak) {
      peak = weight * weight * it->second.psd[i];
      peak_f = f;
    }
  }
  return peak_f;
}

// Missing values are empty cells (a NaN would not compare equal to itself when runs are reproduced).
TableCell Cell(double value) { return std::isfinite(value) ? TableCell(value) : TableCell(std::string()); }

PlotSeries Line(const std::string& title, std::vector<double> x, std::vector<double> y,
                PlotSeries::Style style = PlotSeries::Style::kLinesPoints, int color = -1) {
  PlotSeries s;
  s.title = title;
  s.x = std::move(x);
  s.y = std::move(y);
  s.style = style;
  s.style_index = color;
  return s;
}

// config.resolved.json: the base sections with every default (variants keep their own overrides on
// top). The base sections are parsed even when every variant overrides what is wrong in them.
nlohmann::json ResolvedConfig(const ExperimentConfig& config) {
  nlohmann::json resolved = config.Resolved();
  resolved["vehicle"] = vehicle::ToJson(vehicle::ParseTrainParams(config.vehicle.is_null() ? nlohmann::json::object() : config.vehicle, "vehicle"));
  resolved["analysis"] = ToJson(ParseAnalysis(config.analysis));
  return resolved;
}

}  // namespace

void ValidateVehicleJob(const ExperimentConfig& config) {
  (void)ParseVariants(config);
  (void)ResolvedConfig(config);
}

int RunVehicleJob(const ExperimentConfig& config, const RunContext& context) {
  std::vector<VariantSetup> variants = ParseVariants(config);
  const nlohmann::json resolved = ResolvedConfig(config);
  std::vector<std::string> notes;
  StagedOutput staged(context.out_dir);
  const OutputDirectory& out = staged.staging();
  PlotCollector plots(out, config.output.plots);
  std::ostream& log = LogStream(context);

  struct CaseKey {
    int variant;
    std::size_t speed;
  };
  std::vector<CaseKey> keys;
  for (std::size_t v = 0; v < variants.size(); ++v)
    for (std::size_t s = 0; s < variants[v].analysis.speeds_km_h.size(); ++s) keys.push_back({static_cast<int>(v), s});
  std::vector<CaseResult> cases(keys.size());
  ProgressReporter progress("vehicle", keys.size(), context.progress);
  // Cases are independent (own model, own profile from the fixed seed): identical for any thread count.
  ParallelFor(static_cast<int>(keys.size()), context.threads, [&](int k) {
    const VariantSetup& v = variants[static_cast<std::size_t>(keys[static_cast<std::size_t>(k)].variant)];
    CaseResult& c = cases[static_cast<std::size_t>(k)];
    c.variant = keys[static_cast<std::size_t>(k)].variant;
    c.speed_km_h = v.analysis.speeds_km_h[keys[static_cast<std::size_t>(k)].speed];
    const vehicle::LinearTrainModel model = vehicle::BuildTrain(v.train, c.speed_km_h * kKmh);
    if (v.analysis.eigen.enabled) c.eigen = vehicle_job::Eigen(model);
    if (v.analysis.frequency_domain.enabled)
      c.fd = vehicle_job::FrequencyDomain(v.train, model, v.track, v.analysis.frequency_domain.f_min_Hz,
                                          v.analysis.frequency_domain.f_max_Hz, v.analysis.frequency_domain.df_Hz,
                                          v.analysis.frequency_domain.windshield_amplitude_m);
    if (v.analysis.time_domain.enabled) RunTimeDomain(v, model, &c);
    progress.Advance();
  });
  // Critical speeds need scans beyond the listed speeds: one per variant, serial over variants.
  std::vector<std::optional<double>> critical(variants.size());
  ParallelFor(static_cast<int>(variants.size()), context.threads, [&](int v) {
    if (variants[static_cast<std::size_t>(v)].analysis.eigen.enabled)
      critical[static_cast<std::size_t>(v)] = vehicle_job::CriticalSpeed(
          variants[static_cast<std::size_t>(v)].train,
          variants[static_cast<std::size_t>(v)].analysis.eigen.critical_speed_max_km_h * kKmh);
  });
  progress.Finish();

  // Tables, per variant and across variants (the same columns plus "variant").
  const std::vector<std::string> cars = [&] {
    std::vector<std::string> labels;
    for (std::size_t i = 0; i < variants[0].train.cars.size(); ++i) labels.push_back(vehicle::CarLabel(variants[0].train, static_cast<int>(i)));
    return labels;
  }();
  auto make = [](std::vector<std::string> columns) {
    Table t;
    t.columns = std::move(columns);
    return t;
  };
  struct Tables {
    Table eigen, least, sperling, rms, psd, trans;
  };
  std::vector<Tables> per(variants.size());
  for (auto& t : per) {
    t.eigen = make({"speed_km_h", "rank", "f_Hz", "zeta", "dominant_dof", "lateral_share", "re_s", "im_s"});
    t.least = make({"speed_km_h", "f_Hz", "zeta", "dominant_dof", "critical_speed_km_h"});
    t.sperling = make({"speed_km_h", "car", "position", "direction", "method", "W"});
    t.rms = make({"speed_km_h", "car", "quantity", "method", "value"});
    t.psd = make({"speed_km_h", "channel", "method", "f_Hz", "psd"});
    t.trans = make({"speed_km_h", "car", "bogie", "stage", "direction", "method", "f_Hz", "ratio"});
  }
  Table comparison = make({"variant", "speed_km_h", "car", "direction", "sperling_frequency_domain",
                           "sperling_time_domain_max", "rms_ay_frequency_domain", "rms_az_frequency_domain",
                           "rms_ay_time_domain_max_5s", "rms_az_time_domain_max_5s", "least_damped_zeta",
                           "critical_speed_km_h", "max_subunit_stroke_m", "sperling_peak_f_Hz_frequency_domain",
                           "sperling_peak_f_Hz_time_domain", "carbody_mode_f_Hz", "carbody_mode_zeta"});
  nlohmann::json failures = nlohmann::json::array();
  const auto sperling_channels = SperlingChannels(cars);
  const auto rms_channels = RmsChannels(cars);
  for (const CaseResult& c : cases) {
    Tables& t = per[static_cast<std::size_t>(c.variant)];
    const VariantSetup& v = variants[static_cast<std::size_t>(c.variant)];
    const std::optional<double>& vcrit = critical[static_cast<std::size_t>(c.variant)];
    const TableCell crit_cell = vcrit ? TableCell(*vcrit / kKmh) : TableCell(std::string());
    if (v.analysis.eigen.enabled) {
      for (std::size_t r = 0; r < c.eigen.modes.size(); ++r) {
        const auto& m = c.eigen.modes[r];
        t.eigen.AddRow({c.speed_km_h, static_cast<double>(r + 1), m.f_Hz, m.zeta, m.dominant_dof, m.lateral_share, m.re, m.im});
      }
      t.least.AddRow({c.speed_km_h, Cell(c.eigen.least.f_Hz), Cell(c.eigen.least.zeta), c.eigen.least.dominant_dof, crit_cell});
    }
    for (const auto& ch : sperling_channels) {
      if (v.analysis.frequency_domain.enabled)
        t.sperling.AddRow({c.speed_km_h, ch.car, ch.position, ch.direction_name, std::string("frequency_domain"),
                           Cell(Lookup(c.fd.sperling, ch.channel))});
      if (v.analysis.time_domain.enabled && c.td_ok) {
        t.sperling.AddRow({c.speed_km_h, ch.car, ch.position, ch.direction_name, std::string("time_domain_max"),
                           Cell(Lookup(c.td_sperling_max, ch.channel))});
        t.sperling.AddRow({c.speed_km_h, ch.car, ch.position, ch.direction_name, std::string("time_domain_mean"),
                           Cell(Lookup(c.td_sperling_mean, ch.channel))});
      }
    }
    for (const auto& ch : rms_channels) {
      if (v.analysis.frequency_domain.enabled)
        t.rms.AddRow({c.speed_km_h, ch.car, ch.quantity, std::string("frequency_domain"), Cell(Lookup(c.fd.rms, ch.channel))});
      if (v.analysis.time_domain.enabled && c.td_ok)
        t.rms.AddRow({c.speed_km_h, ch.car, ch.quantity, std::string("time_domain_max_5s"), Cell(Lookup(c.td_rms_max, ch.channel))});
    }
    // PSDs of the car-body floor accelerations (frequency domain on its grid, time domain by Welch).
    // The analysis grid is fine (0.0025 Hz): the tables keep at most ~2000 lines per channel.
    for (const auto& [name, spectrum] : c.fd.psd) {
      if (name.find(".floor_centre.") == std::string::npos) continue;
      const std::size_t stride = std::max<std::size_t>(1, spectrum.f_Hz.size() / 2000);
      for (std::size_t i = 0; i < spectrum.f_Hz.size(); i += stride)
        t.psd.AddRow({c.speed_km_h, name, std::string("frequency_domain"), spectrum.f_Hz[i], spectrum.psd[i]});
    }
    for (const auto& [name, spectrum] : c.td_spectra) {
      if (name.find(".floor_centre.") == std::string::npos) continue;
      for (std::size_t i = 0; i < spectrum.f_Hz.size(); ++i)
        if (spectrum.f_Hz[i] > 0.0) t.psd.AddRow({c.speed_km_h, name, std::string("time_domain"), spectrum.f_Hz[i], spectrum.psd[i]});
    }
    // Transmissibility: primary (axlebox -> bogie frame), secondary (bogie frame -> floor above it).
    for (const auto& car : cars)
      for (int b = 1; b <= 2; ++b)
        for (const char* axis : {"y", "z"}) {
          const std::string bogie = car + ".bogie" + std::to_string(b) + ".a" + axis;
          const std::string axlebox = car + ".ws" + std::to_string(2 * b - 1) + ".a" + axis;
          const std::string floor = car + ".floor_bogie" + std::to_string(b) + ".a" + axis;
          const std::string dir = std::string(axis) == "y" ? "lateral" : "vertical";
          auto add = [&](const std::map<std::string, vehicle::Spectrum>& spectra, const char* method) {
            const auto in_p = spectra.find(axlebox), mid = spectra.find(bogie), out_s = spectra.find(floor);
            if (in_p == spectra.end() || mid == spectra.end() || out_s == spectra.end()) return;
            const std::size_t stride = std::max<std::size_t>(1, mid->second.f_Hz.size() / 2000);
            for (std::size_t i = 0; i < mid->second.f_Hz.size(); i += stride) {
              const double f = mid->second.f_Hz[i];
              if (f <= 0.0) continue;
              const double gi = in_p->second.psd[i], gm = mid->second.psd[i], go = out_s->second.psd[i];
              t.trans.AddRow({c.speed_km_h, car, static_cast<double>(b), std::string("primary"), dir, std::string(method), f,
                              gi > 0 ? std::sqrt(gm / gi) : NAN});
              t.trans.AddRow({c.speed_km_h, car, static_cast<double>(b), std::string("secondary"), dir, std::string(method),
                              f, gm > 0 ? std::sqrt(go / gm) : NAN});
            }
          };
          add(c.fd.psd, "frequency_domain");
          add(c.td_spectra, "time_domain");
        }
    if (v.analysis.time_domain.enabled && !c.td_ok)
      failures.push_back({{"variant", v.label}, {"speed_km_h", c.speed_km_h}, {"message", c.td_message}});
    if (v.analysis.time_domain.enabled && c.td_ok && v.analysis.time_domain.histories)
      out.WriteTable(v.folder + "time_history_" + SpeedTag(c.speed_km_h) + ".csv", c.history);
    for (const auto& car : cars)
      for (int d = 0; d < 2; ++d) {
        const std::string ay = car + ".floor_centre.ay", az = car + ".floor_centre.az";
        const std::string ch = d == 0 ? ay : az;
        comparison.AddRow({v.label, c.speed_km_h, car, std::string(d == 0 ? "lateral" : "vertical"),
                           Cell(Lookup(c.fd.sperling, ch)), Cell(Lookup(c.td_sperling_max, ch)), Cell(Lookup(c.fd.rms, ay)),
                           Cell(Lookup(c.fd.rms, az)), Cell(Lookup(c.td_rms_max, ay)), Cell(Lookup(c.td_rms_max, az)),
                           Cell(v.analysis.eigen.enabled ? c.eigen.least.zeta : NAN), crit_cell, c.max_stroke_m,
                           Cell(SperlingPeak(c.fd.psd, ch)), Cell(SperlingPeak(c.td_spectra, ch)),
                           Cell(v.analysis.eigen.enabled ? c.eigen.carbody.f_Hz : NAN),
                           Cell(v.analysis.eigen.enabled ? c.eigen.carbody.zeta : NAN)});
      }
  }

  // Files and plots per variant.
  nlohmann::json variant_summaries = nlohmann::json::array();
  for (std::size_t v = 0; v < variants.size(); ++v) {
    const VariantSetup& vs = variants[v];
    const Tables& t = per[v];
    if (vs.analysis.eigen.enabled) {
      out.WriteTable(vs.folder + "eigen.csv", t.eigen);
      out.WriteTable(vs.folder + "least_damped.csv", t.least);
    }
    out.WriteTable(vs.folder + "sperling.csv", t.sperling);
    out.WriteTable(vs.folder + "rms.csv", t.rms);
    out.WriteTable(vs.folder + "psd.csv", t.psd);
    out.WriteTable(vs.folder + "transmissibility.csv", t.trans);
    nlohmann::json s = {{"label", vs.label}, {"folder", vs.folder}, {"intercar_element", vehicle::ToString(vs.train.intercar.element)},
                        {"speeds_km_h", vs.analysis.speeds_km_h}};
    if (critical[v]) s["critical_speed_km_h"] = *critical[v] / kKmh;
    else s["critical_speed_km_h"] = nullptr;
    nlohmann::json per_speed = nlohmann::json::array();
    for (const CaseResult& c : cases) {
      if (c.variant != static_cast<int>(v)) continue;
      nlohmann::json e = {{"speed_km_h", c.speed_km_h}};
      if (vs.analysis.eigen.enabled)
        e["least_damped"] = {{"f_Hz", c.eigen.least.f_Hz}, {"zeta", c.eigen.least.zeta}, {"dominant_dof", c.eigen.least.dominant_dof}};
      nlohmann::json w = nlohmann::json::object();
      for (const auto& car : cars) {
        w[car] = {{"lateral_fd", Lookup(c.fd.sperling, car + ".floor_centre.ay")},
                  {"vertical_fd", Lookup(c.fd.sperling, car + ".floor_centre.az")},
                  {"lateral_td_max", Lookup(c.td_sperling_max, car + ".floor_centre.ay")},
                  {"vertical_td_max", Lookup(c.td_sperling_max, car + ".floor_centre.az")}};
      }
      e["sperling_centre"] = w;
      if (vs.analysis.time_domain.enabled) {
        e["time_domain"] = {{"ok", c.td_ok}, {"message", c.td_message}, {"wall_time_s", c.td_wall_s}, {"steps", c.td_steps},
                            {"max_subunit_stroke_m", c.max_stroke_m}};
      }
      per_speed.push_back(e);
    }
    s["per_speed"] = per_speed;
    variant_summaries.push_back(s);
  }
  if (!variants[0].label.empty()) out.WriteTable("comparison.csv", comparison);

  // Plots across variants.
  auto per_variant_speed = [&](const std::function<double(const CaseResult&)>& value, std::size_t v) {
    std::vector<double> x, y;
    for (const CaseResult& c : cases)
      if (c.variant == static_cast<int>(v)) {
        x.push_back(c.speed_km_h);
        y.push_back(value(c));
      }
    return std::make_pair(x, y);
  };
  for (int d = 0; d < 2; ++d) {
    PlotSpec spec;
    const char* dir = d == 0 ? "lateral" : "vertical";
    spec.title = std::string("Sperling index, ") + dir + ", floor above the car centre";
    spec.x_label = "speed [km/h]";
    spec.y_label = "W";
    double v_lo = 1e300, v_hi = -1e300;
    for (const CaseResult& c : cases) {
      v_lo = std::min(v_lo, c.speed_km_h);
      v_hi = std::max(v_hi, c.speed_km_h);
    }
    for (double grade : {2.5, 2.75, 3.0}) {
      PlotSeries g = Line("", {v_lo, v_hi}, {grade, grade}, PlotSeries::Style::kLines);
      g.faint = true;
      spec.series.push_back(g);
    }
    int color = 0;
    for (std::size_t v = 0; v < variants.size(); ++v)
      for (const auto& car : cars) {
        const std::string ch = car + (d == 0 ? ".floor_centre.ay" : ".floor_centre.az");
        const std::string prefix = (variants[v].label.empty() ? "" : variants[v].label + " ") + car;
        if (variants[v].analysis.frequency_domain.enabled) {
          auto [x, y] = per_variant_speed([&](const CaseResult& c) { return Lookup(c.fd.sperling, ch); }, v);
          spec.series.push_back(Line(prefix + " frequency domain", x, y, PlotSeries::Style::kLinesPoints, color));
        }
        if (variants[v].analysis.time_domain.enabled) {
          auto [x, y] = per_variant_speed([&](const CaseResult& c) { return Lookup(c.td_sperling_max, ch); }, v);
          spec.series.push_back(Line(prefix + " time domain (max 5 s)", x, y, PlotSeries::Style::kPoints, color));
        }
        ++color;
      }
    plots.Plot(std::string("plots/sperling_") + dir + ".svg", spec);
  }
  {
    // 5-s RMS per car and DOF (categories on x) at the highest speed.
    PlotSpec spec;
    spec.title = "Car-body acceleration at the highest speed: maximum 5-s RMS (frequency-domain RMS where no time domain ran)";
    spec.x_label = "car and DOF (ax, ay, az at the floor centre; roll, pitch, yaw of the car body)";
    spec.y_label = "RMS [m/s² (ax, ay, az) or rad/s² (roll, pitch, yaw)]";
    for (std::size_t i = 0; i < rms_channels.size(); ++i)
      spec.x_tick_labels.emplace_back(static_cast<double>(i + 1), rms_channels[i].car + " " + rms_channels[i].quantity);
    for (std::size_t v = 0; v < variants.size(); ++v) {
      const CaseResult* best = nullptr;
      for (const CaseResult& c : cases)
        if (c.variant == static_cast<int>(v) && (!best || c.speed_km_h > best->speed_km_h)) best = &c;
      if (!best) continue;
      std::vector<double> x, y;
      for (std::size_t i = 0; i < rms_channels.size(); ++i) {
        x.push_back(static_cast<double>(i + 1));
        const double td = Lookup(best->td_rms_max, rms_channels[i].channel);
        y.push_back(std::isfinite(td) ? td : Lookup(best->fd.rms, rms_channels[i].channel));
      }
      bool any = false;
      for (double value : y) any = any || (std::isfinite(value) && value > 0);
      if (any) spec.series.push_back(Line(variants[v].label.empty() ? "RMS" : variants[v].label, x, y, PlotSeries::Style::kBars));
    }
    spec.log_y = true;
    if (!spec.series.empty()) plots.Plot("plots/rms_per_car_dof.svg", spec);
  }
  {
    // Motor-car floor acceleration spectra (time domain, Welch) and time histories, all variants on one plot.
    for (const char* axis : {"ay", "az"}) {
      PlotSpec spec;
      spec.title = std::string("Motor-car floor acceleration spectrum (") + axis + ", centre), highest speed";
      spec.x_label = "f [Hz]";
      spec.y_label = "PSD [(m/s^2)^2/Hz]";
      spec.log_x = spec.log_y = true;
      for (std::size_t v = 0; v < variants.size(); ++v) {
        const CaseResult* best = nullptr;
        for (const CaseResult& c : cases)
          if (c.variant == static_cast<int>(v) && (!best || c.speed_km_h > best->speed_km_h)) best = &c;
        if (!best) continue;
        for (const auto& car : cars) {
          if (car.empty() || car[0] != 'M') continue;
          const std::string ch = car + ".floor_centre." + axis;
          const auto it = best->td_spectra.find(ch);
          if (it != best->td_spectra.end()) {
            std::vector<double> f, p;
            for (std::size_t i = 0; i < it->second.f_Hz.size(); ++i)
              if (it->second.f_Hz[i] > 0 && it->second.f_Hz[i] <= 50) {
                f.push_back(it->second.f_Hz[i]);
                p.push_back(it->second.psd[i]);
              }
            spec.series.push_back(Line(variants[v].label + " " + car + " time domain", f, p, PlotSeries::Style::kLines));
          }
          const auto fd = best->fd.psd.find(ch);
          if (fd != best->fd.psd.end())
            spec.series.push_back(Line(variants[v].label + " " + car + " frequency domain", fd->second.f_Hz, fd->second.psd,
                                       PlotSeries::Style::kLines));
        }
      }
      if (!spec.series.empty()) plots.Plot(std::string("plots/motor_car_spectrum_") + axis + ".svg", spec);
    }
    PlotSpec spec;
    spec.title = "Motor-car floor lateral acceleration (centre), highest speed, first 10 s";
    spec.x_label = "t [s]";
    spec.y_label = "a_y [m/s^2]";
    for (std::size_t v = 0; v < variants.size(); ++v) {
      const CaseResult* best = nullptr;
      for (const CaseResult& c : cases)
        if (c.variant == static_cast<int>(v) && (!best || c.speed_km_h > best->speed_km_h)) best = &c;
      if (!best || best->history.rows.empty()) continue;
      for (std::size_t col = 1; col < best->history.columns.size(); ++col) {
        if (best->history.columns[col].find(".floor_centre.ay") == std::string::npos) continue;
        std::vector<double> x, y;
        const double t0 = std::get<double>(best->history.rows[0][0]);
        for (const auto& row : best->history.rows) {
          const double t = std::get<double>(row[0]);
          if (t > t0 + 10.0) break;
          x.push_back(t);
          y.push_back(std::get<double>(row[col]));
        }
        spec.series.push_back(Line(variants[v].label + " " + best->history.columns[col], x, y, PlotSeries::Style::kLines));
      }
    }
    if (!spec.series.empty()) plots.Plot("plots/motor_car_time_history.svg", spec);
  }
  {
    // Secondary lateral transmissibility of the motor car's bogie 1 at the highest speed.
    PlotSpec spec;
    spec.title = "Transmissibility, motor car bogie 1, highest speed";
    spec.x_label = "f [Hz]";
    spec.y_label = "|ratio|";
    spec.log_x = spec.log_y = true;
    for (std::size_t v = 0; v < variants.size(); ++v) {
      const Table& t = per[v].trans;
      double top = -1;
      for (const auto& row : t.rows) top = std::max(top, std::get<double>(row[0]));
      for (const char* stage : {"primary", "secondary"})
        for (const char* dir : {"lateral", "vertical"})
          for (const char* method : {"frequency_domain", "time_domain"}) {
            std::vector<double> x, y;
            for (const auto& row : t.rows)
              if (std::get<double>(row[0]) == top && std::get<std::string>(row[1]).rfind("M", 0) == 0 &&
                  std::get<double>(row[2]) == 1.0 && std::get<std::string>(row[3]) == stage &&
                  std::get<std::string>(row[4]) == dir && std::get<std::string>(row[5]) == method) {
                x.push_back(std::get<double>(row[6]));
                y.push_back(std::get<double>(row[7]));
              }
            if (!x.empty())
              spec.series.push_back(Line(variants[v].label + " " + stage + " " + dir + " (" + method + ")", x, y,
                                         PlotSeries::Style::kLines));
          }
    }
    if (!spec.series.empty()) plots.Plot("plots/transmissibility.svg", spec);
  }
  {
    PlotSpec damping, locus;
    damping.title = "Least-damped lateral mode";
    damping.x_label = "speed [km/h]";
    damping.y_label = "damping ratio";
    locus.title = "Root locus over speed (lateral share >= 0.5)";
    locus.x_label = "Re(s) [1/s]";
    locus.y_label = "Im(s)/(2 pi) [Hz]";
    for (std::size_t v = 0; v < variants.size(); ++v) {
      if (!variants[v].analysis.eigen.enabled) continue;
      auto [x, y] = per_variant_speed([](const CaseResult& c) { return c.eigen.least.zeta; }, v);
      damping.series.push_back(Line(variants[v].label.empty() ? "zeta" : variants[v].label, x, y));
      std::vector<double> re, im;
      for (const CaseResult& c : cases)
        if (c.variant == static_cast<int>(v))
          for (const auto& m : c.eigen.modes)
            if (m.lateral_share >= 0.5 && m.im > 0) {
              re.push_back(m.re);
              im.push_back(m.f_Hz);
            }
      locus.series.push_back(Line(variants[v].label.empty() ? "modes" : variants[v].label, re, im, PlotSeries::Style::kPoints));
    }
    if (!damping.series.empty()) {
      plots.Plot("plots/least_damping_vs_speed.svg", damping);
      plots.Plot("plots/root_locus.svg", locus);
    }
  }

  nlohmann::json summary = {{"kind", "vehicle"}, {"name", config.name}, {"cars", cars}, {"analysis", ToJson(variants[0].analysis)}};
  summary["variants"] = variant_summaries;
  summary["failures"] = failures;
  summary["plots"] = plots.written();
  nlohmann::json warnings = plots.warnings();
  for (const auto& n : notes) warnings.push_back(n);
  summary["warnings"] = warnings;
  summary["status"] = failures.empty() ? "ok" : "not_converged";
  out.WriteJson("summary.json", summary);
  WriteRunRecords(out, context, resolved, {}, variants[0].analysis.time_domain.seed.value_or(variants[0].track.seed));
  staged.Commit();

  for (const auto& w : warnings) std::cerr << "warning: " << w.get<std::string>() << "\n";
  for (const auto& f : failures)
    std::cerr << "not converged: " << (f["variant"].get<std::string>().empty() ? "" : f["variant"].get<std::string>() + ", ")
              << FormatNumber(f["speed_km_h"].get<double>()) << " km/h: " << f["message"].get<std::string>() << "\n";
  log << "vehicle: " << variants.size() << " variant(s) x speeds, " << cases.size() << " cases, " << failures.size()
      << " time-domain failures\n";
  for (const auto& s : variant_summaries) {
    log << "  " << (s["label"].get<std::string>().empty() ? "train" : s["label"].get<std::string>()) << ": critical speed "
        << (s["critical_speed_km_h"].is_null() ? std::string("above the scan") : FormatSignificant(s["critical_speed_km_h"].get<double>(), 4) + " km/h")
        << "\n";
  }
  log << "  results: " << context.out_dir.string() << "/ (sperling.csv, rms.csv, eigen.csv"
      << (variants[0].label.empty() ? "" : ", comparison.csv") << ")\n";
  log << "  summary: " << (context.out_dir / "summary.json").string() << "\n";
  return failures.empty() ? kExitOk : kExitNotConverged;
}

}  // namespace pneushield
