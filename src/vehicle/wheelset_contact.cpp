#include "pneushield/vehicle/wheelset_contact.hpp"

#include <algorithm>
#include <cmath>
#include <utility>

#include "core/curve_impl.hpp"
#include "pneushield/core/error.hpp"

namespace pneushield::vehicle {
namespace {

// The crown radius of a 60E1 rail head (EN 13674-1): the rail's cross curvature of the conical geometry
// when a saturating law needs a contact ellipse.
constexpr double kConicalRailCrownRadius_m = 0.3;

void Require(bool ok, const std::string& what) {
  if (!ok) throw InputError(what);
}

}  // namespace

WheelsetContact::WheelsetContact(WheelsetContactParams params) : params_(std::move(params)) {
  const auto& p = params_;
  Require(p.half_contact_distance_m > 0, "vehicle.wheelset.half_gauge_m = " + FormatNumber(p.half_contact_distance_m) +
                                             ": must be > 0");
  Require(p.nominal_rolling_radius_m > 0, "vehicle.contact.nominal_rolling_radius_m = " +
                                              FormatNumber(p.nominal_rolling_radius_m) + ": must be > 0");
  Require(p.wheel_load_N > 0, "wheel load " + FormatNumber(p.wheel_load_N) + " N: must be > 0");
  Require(p.creep.friction_coefficient > 0, "vehicle.contact.friction_coefficient = " +
                                                FormatNumber(p.creep.friction_coefficient) + ": must be > 0");
  Require(p.coefficients_from_hertz || p.creep.kind == contact::CreepLawKind::kLinear,
          std::string("vehicle.contact.creep_law = \"") + contact::ToString(p.creep.kind) +
              "\": constant creep coefficients (f11_N, f22_N, ...) serve the linear law only; a saturating law "
              "takes its ellipse from Hertz");
  if (p.geometry && p.coefficients_from_hertz) {
    std::vector<double> row_y;
    ProfileColumns columns;
    for (const contact::ContactGeometryRow& row : p.geometry->rows()) {
      row_y.push_back(row.y_m);
      columns.values[kRadiusLeft].push_back(row.left.rolling_radius_m);
      columns.values[kRadiusRight].push_back(row.right.rolling_radius_m);
      columns.values[kAngleLeft].push_back(row.left.contact_angle_rad);
      columns.values[kAngleRight].push_back(row.right.contact_angle_rad);
      for (bool left : {true, false}) {
        const contact::WheelContact& w = left ? row.left : row.right;
        const contact::CreepContact c = ContactOf(w.rolling_radius_m, w.contact_angle_rad, w.wheel_curvature_1_per_m,
                                                  w.rail_curvature_1_per_m);
        const double fields[kEllipseFields] = {c.ellipse.a_m, c.ellipse.b_m, c.kalker.c11,
                                               c.kalker.c22,  c.kalker.c23,  c.kalker.c33};
        const int first = left ? kEllipseLeft : kEllipseRight;
        for (int k = 0; k < kEllipseFields; ++k) columns.values[first + k].push_back(fields[k]);
      }
    }
    // The geometry's columns get the slopes the table's own interpolant has (the same values as At).
    for (int k = 0; k < kProfileFields; ++k)
      columns.slopes[k] = pneushield::internal::MonotoneCubicSlopes(row_y, columns.values[k]);
    row_y_ = std::move(row_y);
    profile_columns_ = std::move(columns);
  }
  if (p.flange.enabled) {
    Require(p.flange.clearance_m > 0, "vehicle.contact.flange.clearance_m = " + FormatNumber(p.flange.clearance_m) +
                                          ": must be > 0");
    Require(p.flange.stiffness_N_per_m > 0, "vehicle.contact.flange.stiffness_N_per_m = " +
                                                FormatNumber(p.flange.stiffness_N_per_m) + ": must be > 0");
  }
}

double WheelsetContact::LateralLimit_m() const {
  if (params_.geometry) return std::min(-params_.geometry->y_min_m(), params_.geometry->y_max_m());
  if (params_.delta_r) return std::min(-params_.delta_r->y_m.front(), params_.delta_r->y_m.back());
  return 1e300;
}

contact::CreepContact WheelsetContact::ContactOf(double radius_m, double angle_rad, double wheel_curvature_1_per_m,
                                                double rail_curvature_1_per_m) const {
  const auto& p = params_;
  const double cos_g = std::cos(angle_rad);
  contact::CreepContact c;
  c.normal_load_N = p.wheel_load_N / cos_g;
  c.material = p.material;
  contact::HertzInput hertz;
  hertz.normal_load_N = c.normal_load_N;
  hertz.wheel_rolling_curvature_1_per_m = cos_g / radius_m;
  hertz.wheel_lateral_curvature_1_per_m = wheel_curvature_1_per_m;
  hertz.rail_rolling_curvature_1_per_m = 0.0;
  hertz.rail_lateral_curvature_1_per_m = rail_curvature_1_per_m;
  hertz.material = p.material;
  c.ellipse = contact::SolveHertz(hertz);
  if (!c.ellipse.ok) {
    // Conformal beyond Hertz (a hollow tread as curved as the rail across): the cross curvature sum is
    // held at a tenth of the rolling one (a lateral radius ten times the rolling radius), so the ellipse
    // stays finite and the forces stay bounded by the friction limit.
    hertz.wheel_lateral_curvature_1_per_m = 0.1 * hertz.wheel_rolling_curvature_1_per_m - rail_curvature_1_per_m;
    c.ellipse = contact::SolveHertz(hertz);
    PNEUSHIELD_CHECK(c.ellipse.ok) << "Hertz contact with curvatures " << hertz.wheel_rolling_curvature_1_per_m << ", "
                                    << hertz.wheel_lateral_curvature_1_per_m << ", " << rail_curvature_1_per_m;
  }
  c.kalker = contact::KalkerCoefficientsAt(c.ellipse.a_m / c.ellipse.b_m, p.material.poisson_ratio);
  return c;
}

WheelContactState WheelsetContact::Wheel(double angle_rad, double radius_m, const contact::Creepage& creepage,
                                         double speed_m_s, const contact::CreepContact* creep_contact) const {
  const auto& p = params_;
  WheelContactState w;
  w.normal_load_N = p.wheel_load_N / std::cos(angle_rad);
  w.contact_angle_rad = angle_rad;
  w.rolling_radius_m = radius_m;
  w.creepage = creepage;
  if (!p.coefficients_from_hertz) {
    const auto& f = p.constant_coefficients;
    w.forces.longitudinal_N = -f.f11_N * creepage.longitudinal;
    w.forces.lateral_N = -f.f22_N * creepage.lateral - f.f23_N_m * creepage.spin_1_per_m;
    w.forces.spin_moment_N_m = f.f23_N_m * creepage.lateral - f.f33_N_m2 * creepage.spin_1_per_m;
    return w;
  }
  w.forces = contact::ComputeCreepForces(p.creep, *creep_contact, creepage, speed_m_s);
  return w;
}

WheelsetContactForces WheelsetContact::Forces(const WheelsetMotion& motion, double speed_m_s,
                                              double travel_sign) const {
  const auto& p = params_;
  const double r0 = p.nominal_rolling_radius_m;
  const double b0 = p.half_contact_distance_m;
  const double s = travel_sign;
  const double v = speed_m_s;
  WheelsetContactForces out;

  double r_left, r_right, gamma_left = 0.0, gamma_right = 0.0;
  double wheel_curv_left = 0.0, wheel_curv_right = 0.0;
  double rail_curv_left = 1.0 / kConicalRailCrownRadius_m, rail_curv_right = 1.0 / kConicalRailCrownRadius_m;
  const double y = motion.lateral_relative_m;
  contact::CreepContact contact_left, contact_right;
  if (!row_y_.empty()) {
    // One interval search for the geometry and both ellipses.
    const double y_in = std::clamp(y, row_y_.front(), row_y_.back());
    out.in_range = y_in == y;
    const std::size_t i = pneushield::internal::IntervalOf(row_y_, y_in);
    const ProfileColumns& c = profile_columns_;
    auto at = [&](int k) { return pneushield::internal::HermiteValueIn(i, row_y_, c.values[k], c.slopes[k], y_in); };
    r_left = at(kRadiusLeft);
    r_right = at(kRadiusRight);
    gamma_left = at(kAngleLeft);
    gamma_right = at(kAngleRight);
    for (bool left : {true, false}) {
      contact::CreepContact& wheel = left ? contact_left : contact_right;
      const int first = left ? kEllipseLeft : kEllipseRight;
      wheel.normal_load_N = p.wheel_load_N / std::cos(left ? gamma_left : gamma_right);
      wheel.material = p.material;
      wheel.ellipse.ok = true;
      wheel.ellipse.a_m = at(first);
      wheel.ellipse.b_m = at(first + 1);
      wheel.kalker = {at(first + 2), at(first + 3), at(first + 4), at(first + 5)};
    }
  } else if (p.geometry) {
    const contact::ContactGeometryTable& table = *p.geometry;
    const double y_in = std::clamp(y, table.y_min_m(), table.y_max_m());
    out.in_range = y_in == y;
    const contact::ContactGeometryRow row = table.At(y_in);
    r_left = row.left.rolling_radius_m;
    r_right = row.right.rolling_radius_m;
    gamma_left = row.left.contact_angle_rad;
    gamma_right = row.right.contact_angle_rad;
    wheel_curv_left = row.left.wheel_curvature_1_per_m;
    wheel_curv_right = row.right.wheel_curvature_1_per_m;
    rail_curv_left = row.left.rail_curvature_1_per_m;
    rail_curv_right = row.right.rail_curvature_1_per_m;
  } else if (p.delta_r) {
    const double y_in = std::clamp(y, p.delta_r->y_m.front(), p.delta_r->y_m.back());
    out.in_range = y_in == y;
    const double half = 0.5 * p.delta_r->Value(y_in);
    r_left = r0 + half;
    r_right = r0 - half;
  } else {
    r_left = r0 + p.conicity * y;
    r_right = r0 - p.conicity * y;
  }
  const double delta_r = r_left - r_right;
  const double lateral_creep = motion.lateral_velocity_m_s / v - s * motion.yaw_rad;
  contact::Creepage left, right;
  left.longitudinal = -s * delta_r / (2.0 * r0) - b0 * motion.yaw_rate_rad_s / v;
  right.longitudinal = s * delta_r / (2.0 * r0) + b0 * motion.yaw_rate_rad_s / v;
  left.lateral = lateral_creep / std::cos(gamma_left);
  right.lateral = lateral_creep / std::cos(gamma_right);
  left.spin_1_per_m = motion.yaw_rate_rad_s * std::cos(gamma_left) / v - s * std::sin(gamma_left) / r0;
  right.spin_1_per_m = motion.yaw_rate_rad_s * std::cos(gamma_right) / v + s * std::sin(gamma_right) / r0;

  if (row_y_.empty() && p.coefficients_from_hertz) {
    contact_left = ContactOf(r_left, gamma_left, wheel_curv_left, rail_curv_left);
    contact_right = ContactOf(r_right, gamma_right, wheel_curv_right, rail_curv_right);
  }
  out.left = Wheel(gamma_left, r_left, left, v, &contact_left);
  out.right = Wheel(gamma_right, r_right, right, v, &contact_right);
  out.left.lateral_force_N =
      out.left.forces.lateral_N * std::cos(gamma_left) - out.left.normal_load_N * std::sin(gamma_left);
  out.right.lateral_force_N =
      out.right.forces.lateral_N * std::cos(gamma_right) + out.right.normal_load_N * std::sin(gamma_right);
  if (!p.geometry && !p.delta_r && p.flange.enabled) {
    // The flange of the wheel on the side the wheelset moved to meets its rail beyond the clearance.
    const double excess = std::abs(y) - p.flange.clearance_m;
    if (excess > 0) {
      const double force = p.flange.stiffness_N_per_m * excess;
      if (y > 0) out.left.lateral_force_N -= force;
      else out.right.lateral_force_N += force;
    }
  }
  out.lateral_N = out.left.lateral_force_N + out.right.lateral_force_N;
  if (!p.geometry) out.lateral_N -= p.gravitational_stiffness_N_per_m * y;  // k_g of the linear model
  out.yaw_moment_N_m = b0 * (out.right.forces.longitudinal_N - out.left.forces.longitudinal_N) +
                       out.left.forces.spin_moment_N_m * std::cos(gamma_left) +
                       out.right.forces.spin_moment_N_m * std::cos(gamma_right);
  return out;
}

}  // namespace pneushield::vehicle
