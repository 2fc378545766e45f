#include "pneushield/model/maxwell_damper.hpp"

#include <algorithm>
#include <cmath>

#include "pneushield/core/enum_names.hpp"
#include "pneushield/core/error.hpp"

namespace pneushield {
namespace {

constexpr EnumName<DamperLaw> kLawNames[] = {
    {DamperLaw::kLinear, "linear"}, {DamperLaw::kBilinear, "bilinear"}, {DamperLaw::kTable, "table"}};

bool Fail(std::string* why, const std::string& key, double value, const std::string& rule) {
  if (why) *why = key + " = " + FormatNumber(value) + ": " + rule;
  return false;
}

// Piecewise-linear interpolation with linear extrapolation from the end segments.
double Interpolate(const std::vector<double>& xs, const std::vector<double>& ys, double x, double* slope) {
  std::size_t i = static_cast<std::size_t>(std::upper_bound(xs.begin(), xs.end(), x) - xs.begin());
  i = std::clamp<std::size_t>(i, 1, xs.size() - 1);
  const double s = (ys[i] - ys[i - 1]) / (xs[i] - xs[i - 1]);
  if (slope) *slope = s;
  return ys[i - 1] + s * (x - xs[i - 1]);
}

}  // namespace

DamperLaw DamperLawFromString(const std::string& name) { return EnumFromString(kLawNames, name, "damper law"); }

std::string ToString(DamperLaw law) { return EnumToString(kLawNames, law); }

bool MaxwellDamperParams::IsValid(std::string* why) const {
  const std::string p = "damper.";
  if (!(series_stiffness_N_per_m > 0.0) || !std::isfinite(series_stiffness_N_per_m))
    return Fail(why, p + "series_stiffness_N_per_m", series_stiffness_N_per_m, "must be > 0");
  if (law != DamperLaw::kTable &&
      (!(damping_Ns_per_m > 0.0) || !std::isfinite(damping_Ns_per_m)))
    return Fail(why, p + "damping_Ns_per_m", damping_Ns_per_m, "must be > 0");
  if (law == DamperLaw::kBilinear) {
    if (!(blowoff_velocity_m_per_s > 0.0) || !std::isfinite(blowoff_velocity_m_per_s))
      return Fail(why, p + "blowoff_velocity_m_per_s", blowoff_velocity_m_per_s,
                  "must be > 0 for the bilinear law");
    if (!(post_blowoff_damping_Ns_per_m > 0.0) || !std::isfinite(post_blowoff_damping_Ns_per_m))
      return Fail(why, p + "post_blowoff_damping_Ns_per_m", post_blowoff_damping_Ns_per_m,
                  "must be > 0 for the bilinear law");
  }
  if (law == DamperLaw::kTable) {
    if (force_velocity_table.size() < 2) {
      if (why) *why = p + "force_velocity_table: needs at least 2 points, got " +
                      std::to_string(force_velocity_table.size());
      return false;
    }
    for (std::size_t i = 1; i < force_velocity_table.size(); ++i) {
      if (!(force_velocity_table[i].first > force_velocity_table[i - 1].first) ||
          !(force_velocity_table[i].second > force_velocity_table[i - 1].second)) {
        if (why) *why = p + "force_velocity_table[" + std::to_string(i) +
                        "]: velocity and force must both increase strictly";
        return false;
      }
    }
  }
  return true;
}

MaxwellDamper::MaxwellDamper(const MaxwellDamperParams& params) : params_(params) {
  std::string why;
  if (!params.IsValid(&why)) throw InputError(why);
  if (params.law == DamperLaw::kTable) {
    const auto& table = params.force_velocity_table;
    const bool one_sided = table.front().first >= 0.0;
    if (one_sided) {
      for (auto it = table.rbegin(); it != table.rend(); ++it) {
        if (it->first == 0.0) continue;
        table_velocity_.push_back(-it->first);
        table_force_.push_back(-it->second);
      }
      if (table.front().first != 0.0) {
        table_velocity_.push_back(0.0);
        table_force_.push_back(0.0);
      }
    }
    for (const auto& [v, f] : table) {
      table_velocity_.push_back(v);
      table_force_.push_back(f);
    }
  }
}

double MaxwellDamper::DamperForce(double v) const {
  switch (params_.law) {
    case DamperLaw::kLinear:
      return params_.damping_Ns_per_m * v;
    case DamperLaw::kBilinear: {
      const double v0 = params_.blowoff_velocity_m_per_s;
      const double speed = std::abs(v);
      const double f = speed <= v0 ? params_.damping_Ns_per_m * speed
                                   : params_.damping_Ns_per_m * v0 +
                                         params_.post_blowoff_damping_Ns_per_m * (speed - v0);
      return std::copysign(f, v);
    }
    case DamperLaw::kTable:
      return Interpolate(table_velocity_, table_force_, v, nullptr);
  }
  return 0.0;
}

double MaxwellDamper::DamperVelocity(double force, double* dv_df) const {
  switch (params_.law) {
    case DamperLaw::kLinear:
      *dv_df = 1.0 / params_.damping_Ns_per_m;
      return force / params_.damping_Ns_per_m;
    case DamperLaw::kBilinear: {
      const double f_blowoff = params_.damping_Ns_per_m * params_.blowoff_velocity_m_per_s;
      const double magnitude = std::abs(force);
      double speed;
      if (magnitude <= f_blowoff) {
        speed = magnitude / params_.damping_Ns_per_m;
        *dv_df = 1.0 / params_.damping_Ns_per_m;
      } else {
        speed = params_.blowoff_velocity_m_per_s + (magnitude - f_blowoff) / params_.post_blowoff_damping_Ns_per_m;
        *dv_df = 1.0 / params_.post_blowoff_damping_Ns_per_m;
      }
      return std::copysign(speed, force);
    }
    case DamperLaw::kTable: {
      double slope;
      const double v = Interpolate(table_force_, table_velocity_, force, &slope);
      *dv_df = slope;
      return v;
    }
  }
  return 0.0;
}

bool MaxwellDamper::Derivatives(double x, double, const double* state, double* state_dot) const {
  double dv_df;
  state_dot[0] = DamperVelocity(params_.series_stiffness_N_per_m * (x - state[0]), &dv_df);
  return std::isfinite(state_dot[0]);
}

bool MaxwellDamper::StateJacobian(double x, double, const double* state, double* jacobian) const {
  double dv_df;
  DamperVelocity(params_.series_stiffness_N_per_m * (x - state[0]), &dv_df);
  jacobian[0] = -params_.series_stiffness_N_per_m * dv_df;
  return true;
}

bool MaxwellDamper::DerivativesAndJacobian(double x, double, const double* state, double* state_dot, double* jacobian,
                                           double* state_dot_at_rest) const {
  double dv_df;
  state_dot[0] = DamperVelocity(params_.series_stiffness_N_per_m * (x - state[0]), &dv_df);
  if (!std::isfinite(state_dot[0])) return false;
  if (jacobian) jacobian[0] = -params_.series_stiffness_N_per_m * dv_df;
  if (state_dot_at_rest) state_dot_at_rest[0] = state_dot[0];
  return true;
}

double MaxwellDamper::Force(double x, const double* state) const {
  return params_.series_stiffness_N_per_m * (x - state[0]);
}

std::vector<double> MaxwellDamper::AbsoluteTolerances(double atol_Pa) const {
  // A pressure tolerance on a 0.025 m^2 piston is a force tolerance; Ks turns it into a stroke.
  return {atol_Pa * 0.025 / params_.series_stiffness_N_per_m};
}

bool MaxwellDamper::StateFromShooting(double, const double* z, double* state, double* dstate_dz) const {
  state[0] = z[0];
  dstate_dz[0] = 1.0;
  return true;
}

std::vector<std::string> MaxwellDamper::ParameterNames() const {
  return {"series_stiffness_N_per_m", "damping_Ns_per_m", "blowoff_velocity_m_per_s", "post_blowoff_damping_Ns_per_m"};
}

bool MaxwellDamper::DerivativesParameterJacobian(double x, double, const double* state, double* jacobian) const {
  // xd' = V(F), F = Ks*(x - xd), V the inverse damper law.
  const double stretch = x - state[0];
  const double force = params_.series_stiffness_N_per_m * stretch;
  double dv_df = 0.0;
  DamperVelocity(force, &dv_df);
  jacobian[0] = dv_df * stretch;
  jacobian[1] = jacobian[2] = jacobian[3] = 0.0;
  switch (params_.law) {
    case DamperLaw::kLinear:
      jacobian[1] = -force / (params_.damping_Ns_per_m * params_.damping_Ns_per_m);
      break;
    case DamperLaw::kBilinear: {
      const double c1 = params_.damping_Ns_per_m;
      const double c2 = params_.post_blowoff_damping_Ns_per_m;
      const double v0 = params_.blowoff_velocity_m_per_s;
      const double magnitude = std::abs(force);
      if (magnitude <= c1 * v0) {
        jacobian[1] = -force / (c1 * c1);
      } else {
        // |V| = v0 + (|F| - c1*v0)/c2
        const double sign = force < 0.0 ? -1.0 : 1.0;
        jacobian[1] = -sign * v0 / c2;
        jacobian[2] = sign * (1.0 - c1 / c2);
        jacobian[3] = -sign * (magnitude - c1 * v0) / (c2 * c2);
      }
      break;
    }
    case DamperLaw::kTable:
      break;
  }
  return std::isfinite(jacobian[0]) && std::isfinite(jacobian[1]) && std::isfinite(jacobian[2]) &&
         std::isfinite(jacobian[3]);
}

bool MaxwellDamper::ForceParameterGradient(double x, const double* state, double* gradient) const {
  gradient[0] = x - state[0];
  gradient[1] = gradient[2] = gradient[3] = 0.0;
  return true;
}

bool MaxwellDamper::ShootingStateParameterJacobian(double, const double*, double* jacobian) const {
  jacobian[0] = jacobian[1] = jacobian[2] = jacobian[3] = 0.0;
  return true;
}

void MaxwellDamper::ForceStateGradient(double, const double*, double* gradient) const {
  gradient[0] = -params_.series_stiffness_N_per_m;
}

}  // namespace pneushield
