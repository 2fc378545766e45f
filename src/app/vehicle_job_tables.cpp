#include "vehicle_job_tables.hpp"

#include <algorithm>
#include <cmath>

namespace pneushield::vehicle_job {
namespace {

Table Columns(std::vector<std::string> columns) {
  Table t;
  t.columns = std::move(columns);
  return t;
}

// Where the Sperling integrand B(f)^2 G(f) of a channel's spectrum peaks in 0.5-40 Hz: the band the index
// comes from. NaN when the channel has no spectrum.
double SperlingPeak(const std::map<std::string, vehicle::Spectrum>& spectra, const std::string& channel,
                    vehicle::RideDirection direction) {
  const auto it = spectra.find(channel);
  if (it == spectra.end()) return NAN;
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

TableCell CriticalCell(const std::optional<double>& critical_speed_m_s) {
  return critical_speed_m_s ? TableCell(*critical_speed_m_s / kKmh) : TableCell(std::string());
}

}  // namespace

TableCell Cell(double value) { return std::isfinite(value) ? TableCell(value) : TableCell(std::string()); }

VariantTables EmptyVariantTables() {
  VariantTables t;
  t.eigen = Columns({"speed_km_h", "rank", "f_Hz", "zeta", "dominant_dof", "lateral_share", "re_s", "im_s"});
  t.least = Columns({"speed_km_h", "f_Hz", "zeta", "dominant_dof", "critical_speed_km_h"});
  t.sperling = Columns({"speed_km_h", "car", "position", "direction", "method", "W"});
  t.rms = Columns({"speed_km_h", "car", "quantity", "method", "value"});
  t.psd = Columns({"speed_km_h", "channel", "method", "f_Hz", "psd"});
  t.trans = Columns({"speed_km_h", "car", "bogie", "stage", "direction", "method", "f_Hz", "ratio"});
  return t;
}

Table EmptyComparisonTable() {
  return Columns({"variant", "speed_km_h", "car", "direction", "sperling_frequency_domain", "sperling_time_domain_max",
                  "rms_ay_frequency_domain", "rms_az_frequency_domain", "rms_ay_time_domain_max_5s",
                  "rms_az_time_domain_max_5s", "least_damped_zeta", "critical_speed_km_h", "max_subunit_stroke_m",
                  "sperling_peak_f_Hz_frequency_domain", "sperling_peak_f_Hz_time_domain", "carbody_mode_f_Hz",
                  "carbody_mode_zeta"});
}

void AddCaseRows(const CaseResult& c, const AnalysisSpec& analysis, const TrainChannels& channels,
                 const std::optional<double>& critical_speed_m_s, VariantTables* tables) {
  VariantTables& t = *tables;
  const bool fd = analysis.frequency_domain.enabled;
  const bool td = analysis.time_domain.enabled && c.td.ok;
  if (analysis.eigen.enabled) {
    for (std::size_t r = 0; r < c.eigen.modes.size(); ++r) {
      const auto& m = c.eigen.modes[r];
      t.eigen.AddRow({c.speed_km_h, static_cast<double>(r + 1), m.f_Hz, m.zeta, m.dominant_dof, m.lateral_share, m.re, m.im});
    }
    t.least.AddRow({c.speed_km_h, Cell(c.eigen.least.f_Hz), Cell(c.eigen.least.zeta), c.eigen.least.dominant_dof,
                    CriticalCell(critical_speed_m_s)});
  }
  for (const SperlingChannel& ch : channels.sperling) {
    const std::string& car = channels.cars[static_cast<std::size_t>(ch.car)].label;
    const std::string& name = ch.channel.name;
    if (fd)
      t.sperling.AddRow({c.speed_km_h, car, ch.position, ch.direction_name, std::string("frequency_domain"),
                         Cell(Lookup(c.fd.sperling, name))});
    if (td) {
      t.sperling.AddRow({c.speed_km_h, car, ch.position, ch.direction_name, std::string("time_domain_max"),
                         Cell(Lookup(c.td.sperling_max, name))});
      t.sperling.AddRow({c.speed_km_h, car, ch.position, ch.direction_name, std::string("time_domain_mean"),
                         Cell(Lookup(c.td.sperling_mean, name))});
    }
  }
  for (const RmsChannel& ch : channels.rms) {
    const std::string& car = channels.cars[static_cast<std::size_t>(ch.car)].label;
    if (fd)
      t.rms.AddRow({c.speed_km_h, car, ch.quantity, std::string("frequency_domain"), Cell(Lookup(c.fd.rms, ch.channel.name))});
    if (td)
      t.rms.AddRow({c.speed_km_h, car, ch.quantity, std::string("time_domain_max_5s"),
                    Cell(Lookup(c.td.rms_max, ch.channel.name))});
  }
  // PSDs of the car-body floor accelerations above the car centres (frequency domain on its grid, time
  // domain by Welch). The analysis grid is fine (0.0025 Hz): the tables keep at most ~2000 lines per channel.
  for (const auto& [name, spectrum] : c.fd.psd) {
    if (!channels.IsFloorCentre(name)) continue;
    const std::size_t stride = PsdTableStride(spectrum.f_Hz.size());
    for (std::size_t i = 0; i < spectrum.f_Hz.size(); i += stride)
      t.psd.AddRow({c.speed_km_h, name, std::string("frequency_domain"), spectrum.f_Hz[i], spectrum.psd[i]});
  }
  for (const auto& [name, spectrum] : c.td.spectra) {
    if (!channels.IsFloorCentre(name)) continue;
    for (std::size_t i = 0; i < spectrum.f_Hz.size(); ++i)
      if (spectrum.f_Hz[i] > 0.0) t.psd.AddRow({c.speed_km_h, name, std::string("time_domain"), spectrum.f_Hz[i], spectrum.psd[i]});
  }
  for (const TransmissibilityCurve& curve : c.transmissibility) {
    const std::string& car = channels.cars[static_cast<std::size_t>(curve.car)].label;
    for (std::size_t i = 0; i < curve.f_Hz.size(); ++i) {
      t.trans.AddRow({c.speed_km_h, car, static_cast<double>(curve.bogie), std::string("primary"), curve.direction,
                      curve.method, curve.f_Hz[i], curve.primary[i]});
      t.trans.AddRow({c.speed_km_h, car, static_cast<double>(curve.bogie), std::string("secondary"), curve.direction,
                      curve.method, curve.f_Hz[i], curve.secondary[i]});
    }
  }
}

void AddComparisonRows(const CaseResult& c, const VariantSetup& v, const TrainChannels& channels,
                       const std::optional<double>& critical_speed_m_s, Table* comparison) {
  const bool eigen = v.analysis.eigen.enabled;
  for (const CarChannels& car : channels.cars)
    for (int d = 0; d < 2; ++d) {
      const std::string& ay = car.floor_centre_lateral;
      const std::string& az = car.floor_centre_vertical;
      const std::string& ch = d == 0 ? ay : az;
      const auto direction = d == 0 ? vehicle::RideDirection::kLateral : vehicle::RideDirection::kVertical;
      comparison->AddRow({v.label, c.speed_km_h, car.label, std::string(d == 0 ? "lateral" : "vertical"),
                          Cell(Lookup(c.fd.sperling, ch)), Cell(Lookup(c.td.sperling_max, ch)), Cell(Lookup(c.fd.rms, ay)),
                          Cell(Lookup(c.fd.rms, az)), Cell(Lookup(c.td.rms_max, ay)), Cell(Lookup(c.td.rms_max, az)),
                          Cell(eigen ? c.eigen.least.zeta : NAN), CriticalCell(critical_speed_m_s), c.td.max_stroke_m,
                          Cell(SperlingPeak(c.fd.psd, ch, direction)), Cell(SperlingPeak(c.td.spectra, ch, direction)),
                          Cell(eigen ? c.eigen.carbody.f_Hz : NAN), Cell(eigen ? c.eigen.carbody.zeta : NAN)});
    }
}

namespace {

const std::vector<std::string>& OscillationColumns() {
  static const std::vector<std::string> columns = {
      "carbody_oscillation_f_Hz",     "carbody_oscillation_acc_amplitude_m_s2", "carbody_oscillation_amplitude_mm",
      "wheelset_oscillation_amplitude_mm", "wheelset_lateral_max_mm",          "sigma_y_rms_max_kN",
      "sigma_y_rms_limit_kN"};
  return columns;
}

std::vector<TableCell> OscillationCells(const CarOscillation& o) {
  return {Cell(o.f_Hz),
          Cell(o.acc_amplitude_m_s2),
          Cell(1e3 * o.displacement_amplitude_m),
          Cell(1e3 * o.wheelset_amplitude_m),
          Cell(1e3 * o.wheelset_max_m),
          Cell(1e-3 * o.sigma_y_rms_max_N),
          Cell(1e-3 * o.sigma_y_limit_N)};
}

}  // namespace

Table OscillationTable() {
  Table t;
  t.columns = {"speed_km_h", "car"};
  for (const auto& column : OscillationColumns()) t.columns.push_back(column);
  return t;
}

void AddOscillationRows(const CaseResult& c, const std::vector<std::string>& car_labels, Table* table) {
  for (const CarOscillation& o : c.td.oscillation) {
    std::vector<TableCell> row = {c.speed_km_h, car_labels[static_cast<std::size_t>(o.car)]};
    for (auto& cell : OscillationCells(o)) row.push_back(std::move(cell));
    table->AddRow(row);
  }
}

void AddOscillationColumns(const std::vector<CaseResult>& cases, const std::vector<VariantSetup>& variants,
                           const std::vector<std::string>& car_labels, Table* comparison) {
  bool any = false;
  for (const CaseResult& c : cases) any = any || !c.td.oscillation.empty();
  if (!any) return;
  for (const auto& column : OscillationColumns()) comparison->columns.push_back(column);
  const std::size_t width = OscillationColumns().size();
  // Rows are variant, speed_km_h, car, direction, ...
  for (auto& row : comparison->rows) {
    const CarOscillation* found = nullptr;
    if (std::get<std::string>(row[3]) == "lateral")
      for (const CaseResult& c : cases)
        if (variants[static_cast<std::size_t>(c.variant)].label == std::get<std::string>(row[0]) &&
            c.speed_km_h == std::get<double>(row[1]))
          for (const CarOscillation& o : c.td.oscillation)
            if (car_labels[static_cast<std::size_t>(o.car)] == std::get<std::string>(row[2])) found = &o;
    if (found)
      for (auto& cell : OscillationCells(*found)) row.push_back(std::move(cell));
    else
      for (std::size_t i = 0; i < width; ++i) row.emplace_back(std::string());
  }
}

Table HistoryTable(const TimeHistory& history) {
  Table h;
  h.columns = {"time_s"};
  for (const auto& column : history.columns) h.columns.push_back(column.header);
  for (std::size_t i = 0; i < history.time_s.size(); ++i) {
    std::vector<TableCell> row = {history.time_s[i]};
    for (const auto& column : history.columns) row.push_back(column.values[i]);
    h.AddRow(row);
  }
  return h;
}

Table LinearizationTable(const std::vector<CaseResult>& cases, const std::vector<VariantSetup>& variants) {
  Table t;
  t.columns = {"variant", "speed_km_h", "iterations", "converged", "element", "quantity", "value", "unit"};
  for (const CaseResult& c : cases) {
    if (!c.linearization) continue;
    const vehicle::StatisticalResult& r = *c.linearization;
    const std::string& label = variants[static_cast<std::size_t>(c.variant)].label;
    auto row = [&](const std::string& element, const std::string& quantity, double value, const std::string& unit) {
      t.AddRow({label, c.speed_km_h, static_cast<double>(r.iterations), std::string(r.converged ? "true" : "false"),
                element, quantity, Cell(value), unit});
    };
    for (const auto& u : r.subunits) {
      row(u.port, "stroke_sigma", u.stroke_sigma_m, "m");
      row(u.port, "stroke_amplitude", u.amplitude_m, "m");
    }
    for (const auto& d : r.dampers) {
      row(d.port, "velocity_sigma", d.velocity_sigma_m_per_s, "m/s");
      row(d.port, "equivalent_damping", d.equivalent_damping_Ns_per_m, "N s/m");
    }
    for (const auto& w : r.wheelsets) {
      row(w.body, "lateral_sigma", w.lateral_sigma_m, "m");
      row(w.body, "conicity", w.conicity, "-");
    }
  }
  return t;
}

}  // namespace pneushield::vehicle_job
