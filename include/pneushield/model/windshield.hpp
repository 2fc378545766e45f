#pragma once
// The vibration-damping windshield: N identical subunits between two car ends.
//  - longitudinal mode: every subunit gets the car-end stroke x; forces add.
//  - yaw mode: subunit i sits at lateral position y_i and gets the stroke psi*y_i for a relative yaw
//    angle psi; the output is the moment sum(y_i * F_i).
#include <string>
#include <vector>

#include "pneushield/model/subunit.hpp"

namespace pneushield {

enum class ExcitationMode { kLongitudinal, kYaw };
ExcitationMode ExcitationModeFromString(const std::string& name);  // "longitudinal", "yaw"
std::string ToString(ExcitationMode mode);

struct WindshieldParams {
  int subunit_count = 1;
  std::vector<double> subunit_lateral_positions_m;  // yaw mode: one per subunit
  // Heights z_i on the car-end face above the joint reference point, one per subunit or none (all at
  // joint height): the FMU's pitch lever arms (subunit[k].z); the other commands do not use them.
  std::vector<double> subunit_vertical_positions_m;
  SubunitParams subunit;
  Ambient ambient;
  bool IsValid(ExcitationMode mode, std::string* why) const;
};

// Subunits that see the same stroke up to sign share one integration: a group at lever arm |y| with
// the number of subunits on each side.
struct SubunitGroup {
  double lever_arm_m = 1.0;  // stroke = lever_arm * excitation (1 in longitudinal mode)
  int count_positive = 0;    // subunits with stroke +lever_arm*excitation
  int count_negative = 0;    // subunits with stroke -lever_arm*excitation
};

class Windshield {
 public:
  Windshield(const WindshieldParams& params, ExcitationMode mode);  // throws InputError when invalid
  const WindshieldParams& params() const { return params_; }
  ExcitationMode mode() const { return mode_; }
  const Subunit& subunit() const& { return subunit_; }
  // No subunit of a temporary: the reference would dangle at the end of the full expression.
  void subunit() const&& = delete;
  const std::vector<SubunitGroup>& groups() const { return groups_; }
  // Output factor of one subunit's force in a group: N (longitudinal) or the moment arm (yaw).
  double OutputWeight(const SubunitGroup& group, bool positive_side) const;

 private:
  WindshieldParams params_;
  ExcitationMode mode_;
  Subunit subunit_;
  std::vector<SubunitGroup> groups_;
};

}  // namespace pneushield
