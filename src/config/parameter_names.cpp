#include "pneushield/config/parameter_names.hpp"

#include <cmath>

#include "pneushield/core/error.hpp"

namespace pneushield {

const std::vector<std::string>& SubunitParameterNames() {
  static const std::vector<std::string> names = {
      "main_volume_m3",        "aux_volume_m3",          "effective_area_m2",
      "effective_area_slope_m", "orifice_diameter_m",    "discharge_coefficient",
      "polytropic_exponent",   "charge_gauge_pressure_Pa", "laminar_pressure_ratio",
      "refill_time_constant_s"};
  return names;
}

const std::vector<std::string>& DamperParameterNames() {
  static const std::vector<std::string> names = {"series_stiffness_N_per_m", "damping_Ns_per_m",
                                                 "blowoff_velocity_m_per_s", "post_blowoff_damping_Ns_per_m"};
  return names;
}

double* SubunitParameter(SubunitParams& p, const std::string& name) {
  if (name == "main_volume_m3") return &p.main_volume_m3;
  if (name == "aux_volume_m3") return &p.aux_volume_m3;
  if (name == "effective_area_m2") return &p.effective_area_m2;
  if (name == "effective_area_slope_m") return &p.effective_area_slope_m;
  if (name == "orifice_diameter_m") return &p.orifice_diameter_m;
  if (name == "discharge_coefficient") return &p.discharge_coefficient;
  if (name == "polytropic_exponent") return &p.polytropic_exponent;
  if (name == "charge_gauge_pressure_Pa") return &p.charge_gauge_pressure_Pa;
  if (name == "laminar_pressure_ratio") return &p.laminar_pressure_ratio;
  if (name == "refill_time_constant_s") return &p.refill_time_constant_s;
  return nullptr;
}

double* DamperParameter(MaxwellDamperParams& p, const std::string& name) {
  if (name == "series_stiffness_N_per_m") return &p.series_stiffness_N_per_m;
  if (name == "damping_Ns_per_m") return &p.damping_Ns_per_m;
  if (name == "blowoff_velocity_m_per_s") return &p.blowoff_velocity_m_per_s;
  if (name == "post_blowoff_damping_Ns_per_m") return &p.post_blowoff_damping_Ns_per_m;
  return nullptr;
}

bool IsPositiveParameter(const std::string& name) {
  return name != "effective_area_slope_m" && name != "charge_gauge_pressure_Pa" && name != "refill_time_constant_s";
}

void SetWindshieldParameter(WindshieldParams& params, const std::string& name, double value,
                            const std::string& key_path) {
  if (name == "subunit_count") {
    params.subunit_count = static_cast<int>(std::lround(value));
    return;
  }
  double* field = SubunitParameter(params.subunit, name);
  if (!field)
    throw InputError(key_path + ": unknown parameter '" + name + "' (valid: subunit_count, " +
                     Join(SubunitParameterNames()) + ")");
  *field = value;
}

double GetWindshieldParameter(const WindshieldParams& params, const std::string& name, const std::string& key_path) {
  if (name == "subunit_count") return params.subunit_count;
  WindshieldParams copy = params;
  double* field = SubunitParameter(copy.subunit, name);
  if (!field)
    throw InputError(key_path + ": unknown parameter '" + name + "' (valid: subunit_count, " +
                     Join(SubunitParameterNames()) + ")");
  return *field;
}

void SetDamperParameter(MaxwellDamperParams& params, const std::string& name, double value,
                        const std::string& key_path) {
  double* field = DamperParameter(params, name);
  if (!field)
    throw InputError(key_path + ": unknown parameter '" + name + "' (valid: " + Join(DamperParameterNames()) + ")");
  *field = value;
}

double GetDamperParameter(const MaxwellDamperParams& params, const std::string& name, const std::string& key_path) {
  MaxwellDamperParams copy = params;
  double* field = DamperParameter(copy, name);
  if (!field)
    throw InputError(key_path + ": unknown parameter '" + name + "' (valid: " + Join(DamperParameterNames()) + ")");
  return *field;
}

}  // namespace pneushield
