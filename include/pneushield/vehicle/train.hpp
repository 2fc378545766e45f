#pragma once
// The default train of README "The default train" (a CRH380A-like three-car set) built from plain parameters by loops
// over cars, bogies and wheelsets; a motor car differs from a trailer only by parameters.
#include <array>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "pneushield/model/maxwell_damper.hpp"
#include "pneushield/model/subunit.hpp"
#include "pneushield/model/windshield.hpp"
#include "pneushield/contact/conicity.hpp"
#include "pneushield/contact/contact_geometry.hpp"
#include "pneushield/contact/creep.hpp"
#include "pneushield/vehicle/linear_model.hpp"
#include "pneushield/vehicle/wheelset_contact.hpp"

namespace pneushield::vehicle {

struct CarbodyParams {
  double mass_kg = 40840.0;
  std::array<double, 3> inertia_kg_m2 = {110.2e3, 1666e3, 1572.2e3};  // Ixx, Iyy, Izz
  double cg_height_m = 1.52;
  double floor_height_m = 1.30;
};

struct BogieParams {
  double mass_kg = 2280.0;
  std::array<double, 3> inertia_kg_m2 = {1847.0, 1249.0, 2280.0};
  double cg_height_m = 0.51;
  double semi_distance_m = 8.75;   // l2
  double semi_wheelbase_m = 1.25;  // l1
  double motor_extra_mass_kg = 2000.0;
  bool motor_scale_inertia = true;  // motor bogie inertias x (m + extra)/m
};

struct WheelsetParams {
  double mass_kg = 1901.8;
  std::array<double, 2> inertia_kg_m2 = {685.0, 685.0};  // Ixx (no effect: roll is prescribed), Izz
  double wheel_radius_m = 0.43;   // r0, also the wheelset CG height
  double half_gauge_m = 0.7465;   // b0, half the contact distance
};

// Wheel-rail contact (VEHICLE.md 2, CONTACT.md 8). The default, `conical` with the linear law and no
// flange, is today's linear model; anything else adds a nonlinear contact per wheelset in the time domain
// (train_contact.hpp) while the linear analyses use the linear law at the linearisation amplitude.
enum class ContactGeometryKind { kConical, kProfiles, kDeltaRTable };
std::string ToString(ContactGeometryKind kind);  // "conical", "profiles", "delta_r_table"

// Profiles, time domain: how a wheel's contact carries its load.
enum class ContactLoadSharing {
  kPatch,  // spread over the interpenetration region (ContactGeometryOptions::patch_penetration_m)
  kPoint,  // at the rigid point of least gap (the deeper one where two points compete)
};
std::string ToString(ContactLoadSharing sharing);  // "patch", "point"

struct ContactParams {
  ContactGeometryKind geometry = ContactGeometryKind::kConical;
  double conicity = 0.05;
  double f11_N = 10.2e6;
  double f22_N = 9.4e6;
  double f23_N_m = 0.0;
  double f33_N_m2 = 0.0;
  bool gravitational_stiffness = false;
  ConicalFlange flange;  // conical only
  // Profiles: a built-in name or a file (resolved against the config's folder); the right side defaults to the left.
  std::string wheel_profile = "S1002", rail_profile = "60E1";
  std::string wheel_profile_right, rail_profile_right;
  double track_gauge_m = 1.435;
  double rail_inclination = 1.0 / 40.0;
  double flange_back_spacing_m = 1.360;
  double taping_line_offset_m = 0.070;
  std::optional<double> nominal_rolling_radius_m;  // empty: the wheelset's wheel_radius_m
  double table_half_range_m = 0.012;               // the geometry table spans +-this
  double table_step_m = 5e-5;
  // The time domain's table is smoothed over this lateral distance (Gaussian sigma): the elastic
  // approach's sharing of the load between two contact points, in place of the rigid jump.
  double table_smoothing_m = 1e-4;
  ContactLoadSharing load_sharing = ContactLoadSharing::kPatch;
  // delta_r_table: y and delta r from a CSV file.
  std::string delta_r_file, delta_r_y_column = "y", delta_r_column = "delta_r";
  double contact_distance_m = 1.5;  // e of EN 15302 (delta_r_table)
  // Creep: empty law = linear for conical, polach otherwise.
  std::optional<contact::CreepLawKind> creep_law;
  double friction_coefficient = 0.3;
  contact::PolachParams polach;
  contact::FastsimParams fastsim;
  contact::ElasticMaterial material;
  double linearization_amplitude_m = 0.003;

  // The time domain integrates the contact even where it is the linear law (the ramp-down varies the
  // contact's speed, which only the nonlinear contact sees). Not a config key.
  bool time_domain_contact = false;

  contact::CreepLawKind CreepLaw() const {
    return creep_law ? *creep_law
                     : (geometry == ContactGeometryKind::kConical ? contact::CreepLawKind::kLinear : contact::CreepLawKind::kPolach);
  }
  // True when the time domain integrates a nonlinear contact (anything but conical + linear + no flange).
  bool Nonlinear() const {
    return time_domain_contact || geometry != ContactGeometryKind::kConical || flange.enabled ||
           CreepLaw() != contact::CreepLawKind::kLinear;
  }
  // Filled by PrepareContact (train_contact.hpp) from the keys above, once per configuration.
  std::shared_ptr<const contact::ContactGeometryTable> geometry_table;  // profiles: the rigid geometry
  // Profiles with load_sharing point: the time domain's table (the rigid one, smoothed).
  std::shared_ptr<const contact::ContactGeometryTable> smoothed_table;
  std::shared_ptr<const contact::DeltaRFunction> delta_r;               // profiles and delta_r_table
  // Profiles with load_sharing patch: the time domain's table per static wheel load (N), smoothed.
  std::vector<std::pair<double, std::shared_ptr<const contact::ContactGeometryTable>>> patch_tables;
  double profile_conicity = 0.0;  // tan(gamma_e) at linearization_amplitude_m (EN 15302), profiles and table
};

struct PrimaryParams {
  double semi_span_m = 1.00;
  struct Coil {
    std::array<double, 3> k_N_per_m = {0.98e6, 0.98e6, 1.176e6};
    double height_m = 0.43;
    double cz_N_s_per_m = 10e3;
  } coil;
  struct Node {
    std::array<double, 2> k_N_per_m = {13.72e6, 5.52e6};
    double height_m = 0.446;
    double x_from_bogie_centre_m = 0.75;
  } node;
  struct VerticalDamper {
    double c_N_s_per_m = 19.6e3;
    std::optional<double> series_k_N_per_m;  // empty: plain dashpot
    double x_from_bogie_centre_m = 1.48;
    double height_m = 0.43;
  } vertical_damper;
};

struct SecondaryParams {
  struct AirSpring {
    double semi_span_m = 1.23;
    std::array<double, 3> k_N_per_m = {168.9e3, 168.9e3, 260e3};
    double cz_N_s_per_m = 40e3;
    double top_height_m = 1.00;
    double bottom_height_m = 0.80;
  } air_spring;
  double anti_roll_bar_N_m_per_rad = 1.0e6;
  struct TractionRod {
    double k_N_per_m = 7.882e6;
    double carbody_height_m = 0.3975;
    double bogie_height_m = 0.38;
  } traction_rod;
  struct LateralDamper {
    int count = 2;
    double c_N_s_per_m = 58.8e3;
    std::optional<double> series_k_N_per_m;  // per damper; empty: plain dashpot
    double carbody_height_m = 0.785;
    double bogie_height_m = 0.797;
  } lateral_damper;
  struct YawDamper {
    double c_N_s_per_m = 2452.5e3;
    double series_k_N_per_m = 8.82e6;
    double semi_span_m = 1.35;
    double height_m = 0.415;
    DamperLaw law = DamperLaw::kLinear;  // linear | bilinear (the time domain's law; linearised with c)
    double blow_off_velocity_m_per_s = 0.004;
    double post_blow_off_c_N_s_per_m = 49.95e3;
  } yaw_damper;
};

enum class IntercarElement { kNone, kLinearWindshield, kWindshield, kDampers };
IntercarElement IntercarElementFromString(const std::string& name);  // InputError listing the valid names
std::string ToString(IntercarElement element);
const std::vector<std::string>& IntercarElementNames();

struct IntercarDamper {
  std::array<double, 2> position_m = {0.0, 1.52};  // (y, z) on the car-end face
  char direction = 'x';                              // 'x' or 'y'
  MaxwellDamperParams damper;
};

// Default: twelve subunits of the six-subunit design that replaces one inter-car damper (bellow 0.3407 L,
// auxiliary chamber 9.659 L, 1.049 mm orifice): about the two default dampers over 0.5-3 Hz.
WindshieldParams DefaultTrainWindshield();
// Default: two published yaw-damper-like units (bilinear Maxwell) along x at (y, z) = (+-1.2, 1.52).
std::vector<IntercarDamper> DefaultIntercarDampers();

struct IntercarParams {
  std::optional<double> joint_lever_m;  // L_e; empty: half the car length
  double joint_height_above_cg_m = 0.0;
  struct Coupler {
    double kx_N_per_m = 50e6;
    double cx_N_s_per_m = 0.0;
  } coupler;
  struct Gangway {
    std::array<double, 6> k = {0, 0, 0, 0, 0, 0};  // kx, ky, kz [N/m], kroll, kpitch, kyaw [N m/rad]
    std::array<double, 6> c = {0, 0, 0, 0, 0, 0};
  } gangway;
  IntercarElement element = IntercarElement::kNone;
  struct LinearWindshield {
    double K_N_per_m = 0.0;
    double C_N_s_per_m = 0.0;
    double offset_m = 1.2;  // e
  } linear_windshield;
  WindshieldParams windshield = DefaultTrainWindshield();  // subunit_lateral_positions_m unused here
  // (y, z) per subunit; empty: N points on a circle of radius 1.2 m about (0, h_j), the first at the top,
  // continuing towards +y (left).
  std::vector<std::array<double, 2>> subunit_positions_m;
  std::vector<IntercarDamper> dampers = DefaultIntercarDampers();
};

struct TrainParams {
  std::vector<std::string> cars = {"T", "M", "T"};
  double car_length_m = 25.0;
  TravelDirection travel = TravelDirection::kForward;  // kBackward: the last car leads
  CarbodyParams carbody;
  BogieParams bogie;
  WheelsetParams wheelset;
  ContactParams contact;
  PrimaryParams primary;
  SecondaryParams secondary;
  IntercarParams intercar;
  nlohmann::json track = {{"spectrum", "german_high"}};  // parsed by the track module

  // The rules of the `vehicle` key tables (train_config.cpp), the ones the config is checked against:
  // names the key (vehicle.<...>), the value and the rule broken.
  bool IsValid(std::string* why) const;
};

constexpr double kGravity_m_s2 = 9.81;

// Small-signal linearisation of one subunit (README "Small-signal (Zener) result"): sealed, a Zener element (spring K_lo plus a
// Maxwell branch K_hi - K_lo with c = (K_hi - K_lo) tau); with refill, the two-chamber linear network whose
// dynamic stiffness is the refill formula (states: chamber pressure deviations scaled to deflections).
PortLinearization SubunitLinearization(const Subunit& subunit);

// Car label "T1", "M2", ...; joint name "J12".
std::string CarLabel(const TrainParams& params, int car);
std::string JointName(int front_car);

// Wheelset x positions (front to back over the train), x = 0 at the leading car's centre.
std::vector<double> WheelsetPositions(const TrainParams& params);

// The subunit positions (y, z) in use: the configured ones, or the default circle.
std::vector<std::array<double, 2>> SubunitPositions(const TrainParams& params);
// Joint height h_j and car-end lever L_e in use.
double JointHeight(const TrainParams& params);
double JointLever(const TrainParams& params);

// Throws InputError when params are invalid.
// The static load of one axle of car `car` (0-based): a quarter of the car body, half a bogie, the wheelset.
double StaticAxleLoad_N(const TrainParams& params, int car);

LinearTrainModel BuildTrain(const TrainParams& params, double speed_m_s);

}  // namespace pneushield::vehicle
