#pragma once
// The nonlinear wheel-rail contact of one wheelset in the time domain (CONTACT.md sections 4-7,
// docs/contact.md "The contact in the train"): the contact geometry at the wheelset's lateral
// displacement relative to the track, the normal loads, the creepages of both wheels, a creep law with
// saturation, and (with conical geometry) an optional flange, giving the lateral force and the yaw
// moment on the wheelset.
//
// Kinematics per wheel (train axes: x forward, y left, z up; s = +1 running forward, -1 backward; the
// wheelset's axle turns freely, so the mean longitudinal creepage of its two wheels is zero):
//   xi_x,L = -s dr/(2 r0) - b0 psi'/V           xi_x,R = +s dr/(2 r0) + b0 psi'/V
//   xi_y,i = (y'/V - s psi) / cos(gamma_i)
//   phi_L  = psi' cos(gamma_L)/V - s sin(gamma_L)/r0     phi_R = psi' cos(gamma_R)/V + s sin(gamma_R)/r0
// (dr = r_L - r_R at y - y_t; the lateral creepage uses the absolute y' and psi, as the linear model.)
// Normal load N_i = Q / cos(gamma_i), Q the static wheel load (no wheelset vertical DOF). Forces on the
// wheelset, with F_xi, F_eta, M_n a wheel's creep forces in its contact plane (creep.hpp):
//   F_y = sum_i F_eta,i cos(gamma_i) - N_L sin(gamma_L) + N_R sin(gamma_R)   (+ the conical flange)
//   M_z = b0 (F_xi,R - F_xi,L) + sum_i M_n,i cos(gamma_i)
// With conical geometry (gamma = 0, dr = 2 lambda (y - y_t)) and the linear law with constant
// coefficients this is exactly VEHICLE.md's linear contact (multibody_builder.cpp).
#include <memory>
#include <string>
#include <vector>

#include "pneushield/contact/conicity.hpp"
#include "pneushield/contact/contact_geometry.hpp"
#include "pneushield/contact/creep.hpp"
#include "pneushield/contact/hertz.hpp"

namespace pneushield::vehicle {

// A flange on the conical geometry: a lateral spring of the rail beyond a clearance (CONTACT.md 6).
struct ConicalFlange {
  bool enabled = false;
  double clearance_m = 0.0075;
  double stiffness_N_per_m = 40e6;
};

struct WheelsetContactParams {
  // Profiles: the tabulated geometry (shared by the wheelsets of a train); nullptr: conical.
  std::shared_ptr<const contact::ContactGeometryTable> geometry;
  // Without profiles, a delta-r table (contact angles 0, r = r0 +- delta_r/2); nullptr: the cone.
  std::shared_ptr<const contact::DeltaRFunction> delta_r;
  double conicity = 0.05;  // conical geometry
  ConicalFlange flange;     // conical geometry only
  double gravitational_stiffness_N_per_m = 0.0;  // conical geometry only (k_g of VEHICLE.md 2)
  double half_contact_distance_m = 0.7465;  // b0
  double nominal_rolling_radius_m = 0.43;   // r0
  double wheel_load_N = 0.0;                // Q: the static wheel load (half the axle load)
  contact::CreepLaw creep;
  // true: each wheel's creep coefficients and ellipse from Hertz and Kalker at its contact (profiles);
  // false: the constant coefficients below (and, for Polach and FASTSIM, the ellipse of the Hertz
  // contact they imply is not available: constant coefficients are for the linear law).
  bool coefficients_from_hertz = true;
  contact::LinearCreepCoefficients constant_coefficients;  // per wheel
  contact::ElasticMaterial material;
};

// The wheelset's motion: y relative to the track, its rate, yaw and yaw rate.
struct WheelsetMotion {
  double lateral_relative_m = 0.0;  // y_w - y_t
  double lateral_velocity_m_s = 0.0;  // y_w' (absolute)
  double yaw_rad = 0.0;
  double yaw_rate_rad_s = 0.0;
};

struct WheelContactState {
  double normal_load_N = 0.0;
  double contact_angle_rad = 0.0;
  double rolling_radius_m = 0.0;
  contact::Creepage creepage;
  contact::CreepForces forces;  // in the contact plane, on the wheel
  // The wheel's lateral force on the wheelset in track axes (Y of EN 14363): creep and normal force.
  double lateral_force_N = 0.0;
};

struct WheelsetContactForces {
  double lateral_N = 0.0;       // F_y on the wheelset (the sum of guiding forces, Sigma Y)
  double yaw_moment_N_m = 0.0;  // M_z
  WheelContactState left, right;
  bool in_range = true;  // false: outside the geometry table (the table's edge was used)
};

class WheelsetContact {
 public:
  // Throws InputError for parameters that break a rule (named).
  explicit WheelsetContact(WheelsetContactParams params);
  const WheelsetContactParams& params() const { return params_; }
  // The lateral range of the geometry (profiles): |y - y_t| beyond it leaves the table.
  double LateralLimit_m() const;
  // Forces at speed V (> 0) and travel sign s (+1 forward, -1 backward).
  WheelsetContactForces Forces(const WheelsetMotion& motion, double speed_m_s, double travel_sign) const;

 private:
  // The Hertz ellipse and Kalker's coefficients of one wheel at its contact, solved.
  contact::CreepContact ContactOf(double radius_m, double angle_rad, double wheel_curvature_1_per_m,
                                  double rail_curvature_1_per_m) const;
  // One wheel's creep forces; creep_contact: its ellipse (used when coefficients_from_hertz).
  WheelContactState Wheel(double angle_rad, double radius_m, const contact::Creepage& creepage, double speed_m_s,
                          const contact::CreepContact* creep_contact) const;
  WheelsetContactParams params_;
  // Profiles: per geometry row the rolling radii, contact angles and each wheel's ellipse and Kalker
  // coefficients (a, b, C11, C22, C23, C33), solved once (the Hertz solve is ~20 us, a right-hand side
  // needs 24) and interpolated by the geometry table's monotone cubic: one interval search per call,
  // and the ellipse as smooth in y as the geometry (linear interpolation put a kink in the creep
  // forces at every row, which the integrator resolved with extra steps).
  enum ProfileField { kRadiusLeft, kRadiusRight, kAngleLeft, kAngleRight, kEllipseLeft, kEllipseRight = kEllipseLeft + 6 };
  static constexpr int kEllipseFields = 6;
  static constexpr int kProfileFields = kEllipseRight + kEllipseFields;
  struct ProfileColumns {
    std::vector<double> values[kProfileFields], slopes[kProfileFields];
  };
  std::vector<double> row_y_;  // empty: no per-row table
  ProfileColumns profile_columns_;
};

}  // namespace pneushield::vehicle
