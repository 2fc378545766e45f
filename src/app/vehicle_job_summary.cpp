#include "vehicle_job_summary.hpp"

namespace pneushield::vehicle_job {

nlohmann::json VariantSummary(const VariantSetup& vs, int index, const std::vector<CaseResult>& cases,
                              const TrainChannels& channels, const std::optional<double>& critical_speed_m_s) {
  nlohmann::json s = {{"label", vs.label},
                      {"folder", vs.folder},
                      {"intercar_element", vehicle::ToString(vs.train.intercar.element)},
                      {"speeds_km_h", vs.analysis.speeds_km_h}};
  if (critical_speed_m_s) s["critical_speed_km_h"] = *critical_speed_m_s / kKmh;
  else s["critical_speed_km_h"] = nullptr;
  nlohmann::json per_speed = nlohmann::json::array();
  for (const CaseResult& c : cases) {
    if (c.variant != index) continue;
    nlohmann::json e = {{"speed_km_h", c.speed_km_h}};
    if (vs.analysis.eigen.enabled)
      e["least_damped"] = {{"f_Hz", c.eigen.least.f_Hz}, {"zeta", c.eigen.least.zeta}, {"dominant_dof", c.eigen.least.dominant_dof}};
    nlohmann::json w = nlohmann::json::object();
    for (const CarChannels& car : channels.cars) {
      w[car.label] = {{"lateral_fd", Lookup(c.fd.sperling, car.floor_centre_lateral)},
                      {"vertical_fd", Lookup(c.fd.sperling, car.floor_centre_vertical)},
                      {"lateral_td_max", Lookup(c.td.sperling_max, car.floor_centre_lateral)},
                      {"vertical_td_max", Lookup(c.td.sperling_max, car.floor_centre_vertical)}};
    }
    e["sperling_centre"] = w;
    if (c.linearization)
      e["linearization"] = {{"converged", c.linearization->converged}, {"iterations", c.linearization->iterations},
                            {"max_relative_change", c.linearization->max_relative_change},
                            {"message", c.linearization->message}};
    if (vs.analysis.time_domain.enabled) {
      e["time_domain"] = {{"ok", c.td.ok}, {"message", c.td.message}, {"wall_time_s", c.td.wall_s}, {"steps", c.td.steps},
                          {"max_subunit_stroke_m", c.td.max_stroke_m}};
    }
    per_speed.push_back(e);
  }
  s["per_speed"] = per_speed;
  return s;
}

}  // namespace pneushield::vehicle_job
