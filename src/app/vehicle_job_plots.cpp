#include "vehicle_job_plots.hpp"

#include <cctype>
#include <algorithm>
#include <cmath>
#include <map>
#include <set>
#include <string>
#include <utility>

#include "pneushield/report/plot.hpp"
#include "vehicle_job_tables.hpp"

namespace pneushield::vehicle_job {
namespace {

// Palette colours per variant; the same colour dashed (one palette further on) for a second method.
constexpr int kSecondLook = 7;
constexpr int kBlack = 6;

PlotSeries Series(const std::string& title, std::vector<double> x, std::vector<double> y, PlotSeries::Style style,
                  int style_index) {
  PlotSeries s;
  s.title = title;
  s.x = std::move(x);
  s.y = std::move(y);
  s.style = style;
  s.style_index = style_index;
  return s;
}

std::string VariantName(const VariantSetup& v) { return v.label.empty() ? "train" : v.label; }

// Variant v's cases in case order (the tables' order): speeds and value(case).
std::pair<std::vector<double>, std::vector<double>> OverSpeed(const std::vector<CaseResult>& cases, int v,
                                                             const std::function<double(const CaseResult&)>& value) {
  std::vector<double> x, y;
  for (const CaseResult& c : cases)
    if (c.variant == v) {
      x.push_back(c.speed_km_h);
      y.push_back(value(c));
    }
  return {x, y};
}

// The first motor car from the front (by its type, not its name); -1 when the train has none.
int MotorCar(const TrainChannels& channels) {
  for (std::size_t car = 0; car < channels.cars.size(); ++car)
    if (channels.cars[car].type == vehicle::CarType::kMotor) return static_cast<int>(car);
  return -1;
}

std::string CarTitle(const CarChannels& car) {
  return car.label + (car.type == vehicle::CarType::kMotor ? " (motor car)" : " (trailer car)");
}

// The car's output with the given rms.csv quantity ("ax", "ay", "az", "roll", ...); "" when none.
std::string RmsChannelOf(const TrainChannels& channels, int car, const std::string& quantity) {
  for (const RmsChannel& ch : channels.rms)
    if (ch.car == car && ch.quantity == quantity) return ch.channel.name;
  return "";
}

// Sperling against speed, one file per direction, a panel per car: variants as colours, the frequency
// domain as lines, the time domain (maximum over the 5-s windows) as markers, the GB 5599 grades as
// labelled lines. The key (a variant per colour) sits in the first panel only: the colours mean the
// same in every panel, and the figure's title says which look is which method.
void SperlingOverSpeed(const std::vector<VariantSetup>& variants, const std::vector<CaseResult>& cases,
                       const TrainChannels& channels, PlotCollector* plots) {
  for (int d = 0; d < 2; ++d) {
    const char* dir = d == 0 ? "lateral" : "vertical";
    std::vector<PlotSpec> panels;
    for (std::size_t car = 0; car < channels.cars.size(); ++car) {
      const CarChannels& cc = channels.cars[car];
      const std::string& ch = d == 0 ? cc.floor_centre_lateral : cc.floor_centre_vertical;
      PlotSpec spec;
      spec.title = CarTitle(cc);
      spec.x_label = "speed [km/h]";
      spec.y_label = "W";
      spec.reference_lines = {{2.5, "2.5 excellent"}, {2.75, "2.75 good"}, {3.0, "3.0 qualified"}};
      for (std::size_t v = 0; v < variants.size(); ++v) {
        const int vi = static_cast<int>(v);
        const bool fd = variants[v].analysis.frequency_domain.enabled;
        // The key entry goes on the first series of the variant in the first panel.
        const std::string name = car == 0 ? VariantName(variants[v]) : "";
        if (fd) {
          auto [x, y] = OverSpeed(cases, vi, [&](const CaseResult& c) { return Lookup(c.fd.sperling, ch); });
          spec.series.push_back(Series(name, x, y, PlotSeries::Style::kLines, vi));
        }
        if (variants[v].analysis.time_domain.enabled) {
          auto [x, y] = OverSpeed(cases, vi, [&](const CaseResult& c) { return Lookup(c.td.sperling_max, ch); });
          spec.series.push_back(Series(fd ? "" : name, x, y, PlotSeries::Style::kPoints, vi));
        }
      }
      panels.push_back(spec);
    }
    // Eigen-only runs have no Sperling index to draw.
    bool any = false;
    for (const PlotSpec& panel : panels) any = any || !panel.series.empty();
    if (!any) continue;
    plots->Panels(std::string("plots/sperling_") + dir + ".svg", panels,
                  std::string("Sperling index, ") + dir +
                      ", floor above the car centre (lines: frequency domain; dots: time domain, max over 5 s)");
  }
}

// 5-s RMS per car at the highest speed: translational (ax, ay, az at the floor centre) and rotational (roll,
// pitch, yaw of the car body) panels, the variants' bars side by side. The time domain's maximum 5-s RMS,
// the frequency-domain RMS where no time domain ran.
void RmsPerCarAndDof(const std::vector<VariantSetup>& variants, const std::vector<CaseResult>& cases,
                     const TrainChannels& channels, PlotCollector* plots) {
  const std::vector<std::string> groups[2] = {{"ax", "ay", "az"}, {"roll", "pitch", "yaw"}};
  std::vector<PlotSpec> panels;
  bool any = false;
  for (int g = 0; g < 2; ++g) {
    PlotSpec spec;
    spec.title = g == 0 ? "Translational: floor above the car centre" : "Rotational: car body";
    spec.x_label = "car and DOF";
    spec.y_label = g == 0 ? "RMS [m/s²]" : "RMS [rad/s²]";
    std::vector<std::pair<int, std::string>> categories;  // car, quantity
    for (std::size_t car = 0; car < channels.cars.size(); ++car)
      for (const std::string& q : groups[g])
        if (!RmsChannelOf(channels, static_cast<int>(car), q).empty()) categories.emplace_back(static_cast<int>(car), q);
    for (std::size_t i = 0; i < categories.size(); ++i)
      spec.x_tick_labels.emplace_back(static_cast<double>(i + 1),
                                      channels.cars[static_cast<std::size_t>(categories[i].first)].label + " " + categories[i].second);
    for (std::size_t v = 0; v < variants.size(); ++v) {
      const CaseResult* best = HighestSpeedCase(cases, static_cast<int>(v));
      if (!best) continue;
      std::vector<double> x, y;
      for (std::size_t i = 0; i < categories.size(); ++i) {
        const std::string ch = RmsChannelOf(channels, categories[i].first, categories[i].second);
        x.push_back(static_cast<double>(i + 1));
        const double td = Lookup(best->td.rms_max, ch);
        y.push_back(std::isfinite(td) ? td : Lookup(best->fd.rms, ch));
      }
      bool finite = false;
      for (double value : y) finite = finite || std::isfinite(value);
      if (!finite) continue;
      any = true;
      spec.series.push_back(Series(g == 0 ? VariantName(variants[v]) : "", x, y, PlotSeries::Style::kBars, static_cast<int>(v)));
    }
    // Headroom above the bars for the key.
    double largest = 0.0;
    for (const PlotSeries& s : spec.series)
      for (double value : s.y)
        if (std::isfinite(value)) largest = std::max(largest, value);
    if (largest > 0.0) spec.y_range = std::make_pair(0.0, 1.35 * largest);
    panels.push_back(spec);
  }
  double top_speed = 0.0;
  for (const CaseResult& c : cases) top_speed = std::max(top_speed, c.speed_km_h);
  if (any)
    plots->Panels("plots/rms_per_car_dof.svg", panels,
                  "Car-body acceleration at " + FormatNumber(top_speed) +
                      " km/h: max 5-s RMS (frequency domain where no time domain ran)");
}

// The motor car's floor acceleration spectra (axis ax, ay or az above the car centre) at the highest speed,
// a panel per variant: the time domain (Welch) in the variant's colour, the frequency domain in black, the
// rows of psd.csv up to 20 Hz on a linear frequency axis, four decades below the largest peak.
void MotorCarSpectra(const std::vector<VariantSetup>& variants, const std::vector<CaseResult>& cases,
                     const TrainChannels& channels, PlotCollector* plots) {
  constexpr double kTopHz = 20.0, kDecades = 1e-4;
  const int motor = MotorCar(channels);
  if (motor < 0) return;
  for (const char* axis : {"ax", "ay", "az"}) {
    const std::string ch = RmsChannelOf(channels, motor, axis);
    if (ch.empty()) continue;
    std::vector<PlotSpec> panels;
    double peak = 0.0;
    for (std::size_t v = 0; v < variants.size(); ++v) {
      const CaseResult* best = HighestSpeedCase(cases, static_cast<int>(v));
      if (!best) continue;
      PlotSpec spec;
      spec.title = VariantName(variants[v]) + ", " + FormatNumber(best->speed_km_h) + " km/h";
      spec.x_label = "f [Hz]";
      spec.y_label = "PSD [(m/s²)²/Hz]";
      spec.log_y = true;
      auto add = [&](const vehicle::Spectrum& spectrum, std::size_t stride, const std::string& title, int look) {
        std::vector<double> f, p;
        for (std::size_t i = 0; i < spectrum.f_Hz.size(); i += stride)
          if (spectrum.f_Hz[i] > 0.0 && spectrum.f_Hz[i] <= kTopHz) {
            f.push_back(spectrum.f_Hz[i]);
            p.push_back(spectrum.psd[i]);
            if (std::isfinite(spectrum.psd[i])) peak = std::max(peak, spectrum.psd[i]);
          }
        if (!f.empty()) spec.series.push_back(Series(title, f, p, PlotSeries::Style::kLines, look));
      };
      const auto td = best->td.spectra.find(ch);
      if (td != best->td.spectra.end()) add(td->second, 1, "time domain (Welch)", static_cast<int>(v));
      const auto fd = best->fd.psd.find(ch);
      if (fd != best->fd.psd.end()) add(fd->second, PsdTableStride(fd->second.f_Hz.size()), "frequency domain", kBlack);
      if (!spec.series.empty()) panels.push_back(spec);
    }
    if (panels.empty() || !(peak > 0.0)) continue;
    for (PlotSpec& spec : panels) {
      spec.x_range = std::make_pair(0.0, kTopHz);
      spec.y_range = std::make_pair(kDecades * peak, 2.0 * peak);
    }
    plots->Panels(std::string("plots/motor_car_spectrum_") + axis + ".svg", panels,
                  "Motor car " + channels.cars[static_cast<std::size_t>(motor)].label + ": floor acceleration spectrum, " +
                      axis + " above the car centre, highest speed");
  }
}

// The motor car's floor ax and ay above the car centre, first 10 s at the highest speed: a row per
// variant, the same (symmetric) y range down a column so that the variants compare at a glance.
void MotorCarTimeHistory(const std::vector<VariantSetup>& variants, const std::vector<CaseResult>& cases,
                         const TrainChannels& channels, PlotCollector* plots) {
  constexpr double kShownS = 10.0;
  const int motor = MotorCar(channels);
  if (motor < 0) return;
  const vehicle::Axis axes[2] = {vehicle::Axis::kX, vehicle::Axis::kY};
  std::vector<PlotSpec> panels;
  double largest[2] = {0.0, 0.0};
  for (std::size_t v = 0; v < variants.size(); ++v) {
    const CaseResult* best = HighestSpeedCase(cases, static_cast<int>(v));
    if (!best || best->td.history.time_s.empty()) continue;
    const TimeHistory& h = best->td.history;
    for (int a = 0; a < 2; ++a) {
      PlotSpec spec;
      spec.x_label = "t [s]";
      spec.y_label = a == 0 ? "a_x [m/s²]" : "a_y [m/s²]";
      for (const TimeHistory::Column& column : h.columns) {
        const vehicle::OutputRole& role = column.role;
        if (role.car != motor || role.position != vehicle::OutputPosition::kFloorCentre ||
            role.quantity != vehicle::OutputQuantity::kAcceleration || role.direction != axes[a])
          continue;
        std::vector<double> x, y;
        for (std::size_t i = 0; i < h.time_s.size() && h.time_s[i] <= h.time_s[0] + kShownS; ++i) {
          x.push_back(h.time_s[i]);
          y.push_back(column.values[i]);
          if (std::isfinite(column.values[i])) largest[a] = std::max(largest[a], std::abs(column.values[i]));
        }
        spec.title = VariantName(variants[v]) + ", " + FormatNumber(best->speed_km_h) + " km/h: " + column.header;
        spec.series.push_back(Series("", x, y, PlotSeries::Style::kLines, static_cast<int>(v)));
        break;
      }
      panels.push_back(spec);
    }
  }
  if (panels.empty()) return;
  for (std::size_t p = 0; p < panels.size(); ++p)
    if (largest[p % 2] > 0.0) panels[p].y_range = std::make_pair(-1.05 * largest[p % 2], 1.05 * largest[p % 2]);
  plots->Panels("plots/motor_car_time_history.svg", panels,
                "Motor car " + channels.cars[static_cast<std::size_t>(motor)].label +
                    ": floor acceleration above the car centre, highest speed, first 10 s",
                2);
}

// Transmissibility of the motor car's bogie 1 at the highest speed with curves: primary and secondary
// (rows) by lateral and vertical (columns); variants as colours, the frequency domain solid, the time-domain
// estimate dashed and only inside the track band (outside it the excitation is zero and the ratio noise).
void MotorCarTransmissibility(const std::vector<VariantSetup>& variants, const std::vector<CaseResult>& cases,
                              const TrainChannels& channels, PlotCollector* plots) {
  const int motor = MotorCar(channels);
  if (motor < 0) return;
  auto has_curves = [](const CaseResult& c) {
    for (const auto& curve : c.transmissibility)
      if (!curve.f_Hz.empty()) return true;
    return false;
  };
  std::vector<PlotSpec> panels;
  bool any = false;
  for (const char* stage : {"primary", "secondary"})
    for (const char* dir : {"lateral", "vertical"}) {
      const bool first = panels.empty();
      PlotSpec spec;
      spec.title = std::string(stage) + ", " + dir;
      spec.x_label = "f [Hz]";
      spec.y_label = std::string(stage) == "primary" ? "|frame / axlebox|" : "|floor / frame|";
      spec.log_x = spec.log_y = true;
      for (std::size_t v = 0; v < variants.size(); ++v) {
        const int vi = static_cast<int>(v);
        const CaseResult* best = HighestSpeedCase(cases, vi, has_curves);
        if (!best) continue;
        const auto [band_lo, band_hi] = TrackBand_Hz(variants[v], best->speed_km_h);
        for (const TransmissibilityCurve& curve : best->transmissibility) {
          if (curve.car != motor || curve.bogie != 1 || curve.direction != dir) continue;
          const bool td = curve.method == "time_domain";
          const std::vector<double>& ratio = std::string(stage) == "primary" ? curve.primary : curve.secondary;
          std::vector<double> x, y;
          for (std::size_t i = 0; i < curve.f_Hz.size(); ++i)
            if (!td || (curve.f_Hz[i] >= band_lo && curve.f_Hz[i] <= band_hi)) {
              x.push_back(curve.f_Hz[i]);
              y.push_back(ratio[i]);
            }
          if (x.empty()) continue;
          any = true;
          const std::string title = first && !td ? VariantName(variants[v]) : "";
          spec.series.push_back(Series(title, x, y, PlotSeries::Style::kLines, td ? vi + kSecondLook : vi));
        }
      }
      panels.push_back(spec);
    }
  if (any)
    plots->Panels("plots/transmissibility.svg", panels,
                  "Transmissibility, motor car " + channels.cars[static_cast<std::size_t>(motor)].label +
                      " bogie 1, highest speed (solid: frequency domain; dashed: time domain in the track band)",
                  2);
}

// Below this the "oscillatory" lateral modes are nearly real (the wheelsets' and bogies' slow creep modes):
// far left on the locus, they would squeeze the modes that matter.
constexpr double kRootLocusMinF_Hz = 0.2;

// One mode followed over speed.
struct ModeTrack {
  std::vector<double> speed, re, f;
  std::string dof;  // the dominant DOF at the last speed
};

// Lateral modes (lateral share >= 0.5, Im s > 0) below max_f_Hz followed over speed: at each speed (in
// ascending order) every track takes the closest unclaimed mode of the next speed, closeness being the
// relative change of frequency and the change of damping ratio plus a penalty for another dominant DOF;
// modes no track takes (or too far from every one) start new tracks.
std::vector<ModeTrack> TrackModes(const std::vector<CaseResult>& cases, int variant, double max_f_Hz) {
  constexpr double kOtherDofPenalty = 0.5, kFarthest = 1.0;
  std::vector<const CaseResult*> ordered;
  for (const CaseResult& c : cases)
    if (c.variant == variant) ordered.push_back(&c);
  std::stable_sort(ordered.begin(), ordered.end(),
                   [](const CaseResult* a, const CaseResult* b) { return a->speed_km_h < b->speed_km_h; });
  std::vector<ModeTrack> tracks;
  std::vector<double> last_zeta;
  std::vector<bool> open;  // extended at the previous speed
  for (const CaseResult* c : ordered) {
    std::vector<const Mode*> modes;
    for (const Mode& m : c->eigen.modes)
      if (m.lateral_share >= 0.5 && m.im > 0 && m.f_Hz >= kRootLocusMinF_Hz && m.f_Hz <= max_f_Hz) modes.push_back(&m);
    struct Pair {
      double cost;
      std::size_t track, mode;
    };
    std::vector<Pair> pairs;
    for (std::size_t t = 0; t < tracks.size(); ++t) {
      if (!open[t]) continue;
      for (std::size_t k = 0; k < modes.size(); ++k) {
        const double f0 = tracks[t].f.back();
        const double cost = std::abs(modes[k]->f_Hz - f0) / std::max(f0, 0.1) + std::abs(modes[k]->zeta - last_zeta[t]) +
                            (modes[k]->dominant_dof == tracks[t].dof ? 0.0 : kOtherDofPenalty);
        if (cost < kFarthest) pairs.push_back({cost, t, k});
      }
    }
    std::stable_sort(pairs.begin(), pairs.end(), [](const Pair& a, const Pair& b) { return a.cost < b.cost; });
    std::vector<bool> track_taken(tracks.size(), false), mode_taken(modes.size(), false);
    for (const Pair& p : pairs) {
      if (track_taken[p.track] || mode_taken[p.mode]) continue;
      track_taken[p.track] = mode_taken[p.mode] = true;
      ModeTrack& t = tracks[p.track];
      t.speed.push_back(c->speed_km_h);
      t.re.push_back(modes[p.mode]->re);
      t.f.push_back(modes[p.mode]->f_Hz);
      t.dof = modes[p.mode]->dominant_dof;
      last_zeta[p.track] = modes[p.mode]->zeta;
    }
    for (std::size_t t = 0; t < open.size(); ++t) open[t] = track_taken[t];
    for (std::size_t k = 0; k < modes.size(); ++k) {
      if (mode_taken[k]) continue;
      tracks.push_back({{c->speed_km_h}, {modes[k]->re}, {modes[k]->f_Hz}, modes[k]->dominant_dof});
      last_zeta.push_back(modes[k]->zeta);
      open.push_back(true);
    }
  }
  return tracks;
}

// Root locus of the lateral modes of 0.2-15 Hz (the car-body, bogie and hunting modes ride and stability are
// about): a line per mode across speeds in the variant's colour, a square at each track's highest speed,
// the first variant's tracks labelled with their dominant DOF at that end.
void RootLocus(const std::vector<VariantSetup>& variants, const std::vector<CaseResult>& cases, PlotCollector* plots) {
  constexpr double kMaxF_Hz = 15.0;
  PlotSpec locus;
  locus.x_label = "Re(s) [1/s]";
  locus.y_label = "Im(s)/(2π) [Hz]";
  double lo = HUGE_VAL, hi = -HUGE_VAL;
  for (const CaseResult& c : cases) {
    lo = std::min(lo, c.speed_km_h);
    hi = std::max(hi, c.speed_km_h);
  }
  std::vector<std::pair<std::size_t, std::vector<ModeTrack>>> labelled;
  for (std::size_t v = 0; v < variants.size(); ++v) {
    if (!variants[v].analysis.eigen.enabled) continue;
    const int vi = static_cast<int>(v);
    std::vector<ModeTrack> tracks = TrackModes(cases, vi, kMaxF_Hz);
    PlotSeries ends = Series("", {}, {}, PlotSeries::Style::kPoints, vi + kSecondLook);
    for (std::size_t t = 0; t < tracks.size(); ++t) {
      const std::string title = t == 0 ? VariantName(variants[v]) : "";
      locus.series.push_back(Series(title, tracks[t].re, tracks[t].f, PlotSeries::Style::kLinesPoints, vi));
      if (tracks[t].speed.back() == hi) {
        ends.x.push_back(tracks[t].re.back());
        ends.y.push_back(tracks[t].f.back());
      }
    }
    if (!ends.x.empty()) locus.series.push_back(ends);
    if (labelled.empty()) labelled.emplace_back(v, std::move(tracks));
  }
  if (locus.series.empty()) return;
  locus.title = "Root locus, lateral modes " + FormatNumber(kRootLocusMinF_Hz) + "-" + FormatNumber(kMaxF_Hz) +
                " Hz: a line per mode over " + FormatNumber(lo) + "-" + FormatNumber(hi) + " km/h, squares at " +
                FormatNumber(hi) + " km/h";
  // Labels at the tracks' highest-speed ends, one per spot (mirror-image cars share their eigenvalues).
  const AxisRanges ranges = AxisRangesOf(locus);
  std::vector<std::pair<double, double>> placed;
  for (const auto& [v, tracks] : labelled)
    for (const ModeTrack& t : tracks) {
      const double gx = GraphX(ranges, t.re.back()), gy = GraphY(ranges, t.f.back());
      bool crowded = false;
      for (const auto& [px, py] : placed) crowded = crowded || (std::abs(px - gx) < 0.12 && std::abs(py - gy) < 0.04);
      if (crowded) continue;
      placed.emplace_back(gx, gy);
      locus.labels.push_back({t.re.back(), t.f.back(), t.dof});
    }
  plots->Plot("plots/root_locus.svg", locus);
}

void LeastDamping(const std::vector<VariantSetup>& variants, const std::vector<CaseResult>& cases, PlotCollector* plots) {
  PlotSpec damping;
  damping.title = "Least-damped lateral mode";
  damping.x_label = "speed [km/h]";
  damping.y_label = "damping ratio";
  for (std::size_t v = 0; v < variants.size(); ++v) {
    if (!variants[v].analysis.eigen.enabled) continue;
    auto [x, y] = OverSpeed(cases, static_cast<int>(v), [](const CaseResult& c) { return c.eigen.least.zeta; });
    damping.series.push_back(Series(VariantName(variants[v]), x, y, PlotSeries::Style::kLinesPoints, static_cast<int>(v)));
  }
  if (!damping.series.empty()) plots->Plot("plots/least_damping_vs_speed.svg", damping);
}

// The conicity a variant's linear analyses use: the conical geometry's, else the profiles' or table's
// equivalent conicity (0 until the contact is prepared).
double ConicityOf(const VariantSetup& v) {
  const vehicle::ContactParams& contact = v.train.contact;
  return contact.geometry == vehicle::ContactGeometryKind::kConical ? contact.conicity : contact.profile_conicity;
}

// Stability maps: the least damping ratio over speed x conicity, one per family of variants that differ
// in nothing but the conicity (their vehicle and analysis sections equal once vehicle.contact.conicity is
// taken out), where a family spans more than one conicity.
void StabilityMaps(const std::vector<VariantSetup>& variants, const std::vector<CaseResult>& cases, PlotCollector* plots) {
  std::vector<std::pair<std::string, std::vector<std::size_t>>> families;
  for (std::size_t v = 0; v < variants.size(); ++v) {
    if (!variants[v].analysis.eigen.enabled) continue;
    nlohmann::json vehicle = variants[v].config.vehicle;
    if (vehicle.is_object() && vehicle.contains("contact") && vehicle["contact"].is_object())
      vehicle["contact"].erase("conicity");
    const std::string key = vehicle.dump() + "|" + variants[v].config.analysis.dump();
    auto it = std::find_if(families.begin(), families.end(), [&](const auto& f) { return f.first == key; });
    if (it == families.end()) families.push_back({key, {v}});
    else it->second.push_back(v);
  }
  std::vector<std::vector<std::size_t>> maps;
  for (const auto& [key, members] : families) {
    std::set<double> conicities;
    for (std::size_t v : members) conicities.insert(ConicityOf(variants[v]));
    if (conicities.size() > 1) maps.push_back(members);
  }
  for (std::size_t m = 0; m < maps.size(); ++m) {
    HeatmapSpec map;
    map.x_label = "speed [km/h]";
    map.y_label = "equivalent conicity";
    map.z_label = "least damping ratio";
    // The family's name: what its labels share at the front ("TW lambda 0.1", "TW lambda 0.2" -> "TW lambda").
    std::string common = variants[maps[m].front()].label;
    for (std::size_t v : maps[m]) {
      const std::string& label = variants[v].label;
      std::size_t n = 0;
      while (n < common.size() && n < label.size() && common[n] == label[n]) ++n;
      common.resize(n);
    }
    // Whole words only: "TW lambda 0.05" and "TW lambda 0.1" share "TW lambda", not "TW lambda 0.".
    bool whole = true;
    for (std::size_t v : maps[m]) {
      const std::string& label = variants[v].label;
      whole = whole && (label.size() == common.size() || !std::isalnum(static_cast<unsigned char>(label[common.size()])));
    }
    if (!whole)
      while (!common.empty() && !std::isspace(static_cast<unsigned char>(common.back()))) common.pop_back();
    while (!common.empty() && !std::isalnum(static_cast<unsigned char>(common.back()))) common.pop_back();
    map.title = "Stability map" + (common.empty() ? std::string() : ": " + common) +
                " (least-damped lateral mode; below 0: hunting)";
    for (std::size_t v : maps[m])
      for (const CaseResult& c : cases)
        if (c.variant == static_cast<int>(v) && std::isfinite(c.eigen.least.zeta)) {
          map.x.push_back(c.speed_km_h);
          map.y.push_back(ConicityOf(variants[v]));
          map.z.push_back(c.eigen.least.zeta);
        }
    const std::string name = maps.size() == 1 ? "plots/stability_map.svg"
                             : common.empty()  ? "plots/stability_map_" + std::to_string(m + 1) + ".svg"
                                               : "plots/stability_map_" + Slug(common) + ".svg";
    plots->Heatmap(name, map);
  }
}

}  // namespace

std::pair<double, double> TrackBand_Hz(const VariantSetup& variant, double speed_km_h) {
  double lo = variant.analysis.frequency_domain.f_min_Hz, hi = variant.analysis.frequency_domain.f_max_Hz;
  if (variant.track.spectrum == "tbt3352") {
    // TB/T 3352 is published for wavelengths 2-200 m and zero outside.
    const double speed_m_s = speed_km_h * kKmh;
    lo = std::max(lo, speed_m_s / 200.0);
    hi = std::min(hi, speed_m_s / 2.0);
  }
  return {lo, hi};
}

void PlotVehicleResults(const std::vector<VariantSetup>& variants, const std::vector<CaseResult>& cases,
                        const TrainChannels& channels, PlotCollector* plots) {
  SperlingOverSpeed(variants, cases, channels, plots);
  RmsPerCarAndDof(variants, cases, channels, plots);
  MotorCarSpectra(variants, cases, channels, plots);
  MotorCarTimeHistory(variants, cases, channels, plots);
  MotorCarTransmissibility(variants, cases, channels, plots);
  RootLocus(variants, cases, plots);
  LeastDamping(variants, cases, plots);
  StabilityMaps(variants, cases, plots);
}

}  // namespace pneushield::vehicle_job
