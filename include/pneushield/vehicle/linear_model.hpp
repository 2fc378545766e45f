#pragma once
// The finalized train model: a linear second-order system in the DOFs q (bodies on straight track at
// constant speed V) driven by track inputs u, plus one-port elements ("ports") on generalized
// deflections d = a.q + g.u. Springs and dashpots are folded into K and C; Maxwell links, the windshield
// subunits and the inter-car dampers are ports, so the same element type serves the eigenvalue and
// frequency-domain analyses (through its linearisation) and the time domain (through its ForceElement,
// nonlinear where the element is).
//
//   M q'' + C q' + K q = F0 u + F1 u' - sum_p a_p F_p
//   F_p = the port's force along its deflection (resisting it: a spring k gives F = k d)
//
// A model is immutable once built; the analyses are free functions that take it.
#include <Eigen/Dense>
#include <complex>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "pneushield/model/force_element.hpp"

namespace pneushield::vehicle {

enum class TrackComponent { kAlignment = 0, kVertical = 1, kCrossLevel = 2 };

// Which end of the train leads. The body axes stay fixed to the train (x toward the first car); running
// backward, the last car leads: the creep laws' terms odd in V change sign and the track reaches the
// rearmost wheelset first.
enum class TravelDirection { kForward = 1, kBackward = -1 };
const char* ToString(TravelDirection direction);  // "forward", "backward"
const char* ToString(TrackComponent component);  // "alignment", "vertical", "cross_level"

// Body coordinates in the order of the 6-vector [x, y, z, phi, theta, psi].
enum class Axis { kX = 0, kY = 1, kZ = 2, kRoll = 3, kPitch = 4, kYaw = 5 };
const char* ToString(Axis axis);  // "x", "y", "z", "phi", "theta", "psi"
bool IsTranslation(Axis axis);

// Roles: what a body or an output is in the train, for the analyses to ask for (names are for people).
enum class CarType { kTrailer, kMotor };
const char* ToString(CarType type);  // "trailer", "motor"

enum class BodyKind { kOther, kCarbody, kBogieFrame, kWheelset };

struct BodyRole {
  BodyKind kind = BodyKind::kOther;
  int car = -1;  // 0-based position from the front; -1: the body belongs to no car
  CarType car_type = CarType::kTrailer;
  int index = 0;      // bogie frames 1-2, wheelsets 1-4 within the car, front to back; 0 otherwise
  int wheelset = -1;  // wheelsets: 0-based over the train, front to back (TrackInput::wheelset); else -1
};
BodyRole CarbodyRole(int car, CarType type);
BodyRole BogieFrameRole(int car, CarType type, int bogie);  // bogie 1-2
BodyRole WheelsetRole(int car, CarType type, int index_in_car, int wheelset);

struct Body {
  std::string name;  // "T1.carbody", "M2.bogie1", "T3.ws4"
  BodyRole role;
};

enum class OutputQuantity {
  kOther,
  kAcceleration,          // m/s^2 of a point
  kAngularAcceleration,   // rad/s^2 of a body
  kRelativeDisplacement,  // m, car end against car end
  kRelativeRotation,      // rad, car body against car body
  kStroke,                // m, of an inter-car element (subunit, damper)
};

enum class OutputPosition {
  kOther,
  kFloorCentre,      // car-body floor above the car centre
  kFloorAboveBogie,  // car-body floor above bogie `index`
  kCarbody,          // the car body itself (its rotations)
  kBogieFrame,       // bogie frame `index`, at its centre
  kAxlebox,          // wheelset `index` of the car, at its centre
  kJoint,            // the joint behind car `car`, on its centre line
  kSubunit,          // windshield subunit `index` of the joint behind car `car`
  kIntercarDamper,   // inter-car damper `index` of the joint behind car `car`
};

struct OutputRole {
  int car = -1;  // 0-based from the front; a joint's outputs: the car in front of it; -1: none
  OutputQuantity quantity = OutputQuantity::kOther;
  Axis direction = Axis::kX;
  OutputPosition position = OutputPosition::kOther;
  int index = 0;  // bogie 1-2, wheelset 1-4, subunit or damper 1..N (see OutputPosition); 0 otherwise
  bool operator==(const OutputRole& other) const {
    return car == other.car && quantity == other.quantity && direction == other.direction &&
           position == other.position && index == other.index;
  }
};

// Small-deflection law of a port:  F = stiffness*d + damping*d' + C z,  z' = A z + B d'.
// A Maxwell element (dashpot c in series with spring ks, z = the spring's deflection):
// A = [-ks/c], B = [1], C = [ks]. A Zener subunit: stiffness K_lo plus that Maxwell branch.
struct PortLinearization {
  double stiffness = 0.0;
  double damping = 0.0;
  Eigen::MatrixXd A;      // s x s (s = 0: memoryless)
  Eigen::VectorXd B;      // s
  Eigen::RowVectorXd C;   // s
  int InternalStateCount() const { return static_cast<int>(B.size()); }
  // F / d at angular frequency w (rad/s).
  std::complex<double> DynamicStiffness(double omega) const;
};

struct DescribingFunctionBlend;  // describing_function.hpp

struct Port {
  std::string name;    // "M2.bogie1.yaw_damper_left", "J12.subunit3"
  Eigen::VectorXd a;   // n: d = a.q + g.u
  Eigen::VectorXd g;   // m
  // Time domain: driven by the stroke d (and d'), its state integrated with the train's; nullptr: the
  // linearisation is exact and is integrated instead.
  std::shared_ptr<const ForceElement> element;
  PortLinearization linear;
  // Frequency domain only, optional: K*(f) replacing the linearisation (a describing function).
  std::function<std::complex<double>(double frequency_Hz)> dynamic_stiffness;
  // When that K*(f) is a describing function (or two blended in amplitude): the same law, typed, so that
  // spectra over many ports on one frequency grid locate each frequency once (SetDescribingFunction sets
  // both).
  std::shared_ptr<const DescribingFunctionBlend> describing_function;
  bool lateral = false;  // acts in the lateral plane (y/yaw), for reporting
};

// Linear wheel-rail contact of a wheelset (VEHICLE.md 2): Kalker creep with an equivalent conicity.
struct ContactLaw {
  double conicity = 0.05;
  double f11_N = 10.2e6, f22_N = 9.4e6, f23_N_m = 0.0, f33_N_m2 = 0.0;
  double half_contact_distance_m = 0.7465;  // b0
  double wheel_radius_m = 0.43;             // r0
  double gravitational_stiffness_N_per_m = 0.0;  // k_g (0 = off)
};

class WheelsetContact;
// A wheelset whose wheel-rail contact is nonlinear in the time domain (profiles, saturating creep, a
// flange). Its linear law stays folded into K, C and F0 for the linear analyses; the time domain adds
// the nonlinear contact's forces less that linear law's:  Q += y_row (F_y - F_y,lin) + yaw_row (M_z - M_z,lin).
struct WheelRailPort {
  std::string name;            // the wheelset body's name, "M2.ws3"
  int body = -1;               // the wheelset's index into LinearTrainModel::bodies (its role)
  Eigen::VectorXd y_row;       // n: the wheelset's lateral displacement y = y_row . q
  Eigen::VectorXd yaw_row;     // n: its yaw psi = yaw_row . q
  int alignment_input = -1;    // the track alignment under it (-1: none)
  ContactLaw linear;           // the law folded into K, C, F0
  std::shared_ptr<const WheelsetContact> contact;
};

struct Dof {
  std::string name;  // "T1.carbody.y", "M2.bogie2.psi", "T3.ws4.y"
  std::string body;  // "T1.carbody"
  int car = 0;       // 0-based position from the front
  char axis = 'y';   // x, y, z (translation) or r, p, w (roll phi, pitch theta, yaw psi)
  bool lateral = false;  // y, roll or yaw: counts toward a mode's lateral share
  int body_index = -1;  // into LinearTrainModel::bodies; -1: no declared body (a hand-made model)
};

struct TrackInput {
  std::string name;  // "T1.ws1.alignment"
  int wheelset = 0;  // 0-based over the train, front to back
  TrackComponent component = TrackComponent::kAlignment;
  double x_m = 0.0;  // wheelset position along the train (x forward; leading car centre at 0)
};

// A named acceleration (or any linear quantity) read from the motion: value = map . q'' (for
// accelerations) — displacement outputs (strokes, relative motions) use displacement_map . q + input_map . u.
struct OutputChannel {
  std::string name;  // "M2.floor_centre.ay", "M2.carbody.yaw", "J12.subunit1.stroke"
  std::string unit;  // "m/s^2", "rad/s^2", "m"
  OutputRole role;
  Eigen::RowVectorXd acceleration_map;  // n, or empty
  Eigen::RowVectorXd displacement_map;  // n, or empty
  Eigen::RowVectorXd input_map;         // m, or empty
  // Accelerations of prescribed motion (an axlebox's vertical acceleration is the track's): value +=
  // input_acceleration_map . u''. m, or empty.
  Eigen::RowVectorXd input_acceleration_map;
};

struct LinearTrainModel {
  double speed_m_s = 0.0;
  std::vector<Body> bodies;         // every declared body, in declaration order
  std::vector<Dof> dofs;            // n
  std::vector<TrackInput> inputs;   // m
  Eigen::MatrixXd M, C, K;          // n x n
  Eigen::MatrixXd F0, F1;           // n x m
  std::vector<Port> ports;
  std::vector<WheelRailPort> wheel_rail;  // wheelsets with a nonlinear contact (time domain)
  std::vector<OutputChannel> outputs;
  std::vector<std::string> car_labels;  // "T1", "M2", "T3"

  int DofCount() const { return static_cast<int>(dofs.size()); }
  int InputCount() const { return static_cast<int>(inputs.size()); }
  int DofIndex(const std::string& name) const;        // -1 when absent
  int OutputIndex(const std::string& name) const;     // -1 when absent
  // Lookups by role.
  std::vector<int> BodiesOf(BodyKind kind) const;      // indices into bodies, in declaration order
  const BodyRole* BodyRoleOfDof(int dof) const;        // nullptr: the DOF has no declared body
  int FindOutput(const OutputRole& role) const;        // the first output with that role; -1 when absent
  int FindInput(int wheelset, TrackComponent component) const;  // -1 when absent
  // The cars (0-based) whose car body's type is `type`, front to back.
  std::vector<int> CarsOfType(CarType type) const;
  TravelDirection travel = TravelDirection::kForward;
  // Distance of input i's wheelset behind the train's leading wheelset (>= 0), in the direction of travel.
  double DistanceBehindLead(int input) const;
  // Delay of input i behind the train's leading wheelset: DistanceBehindLead(i)/V.
  double InputDelay(int input) const;
};

}  // namespace pneushield::vehicle
