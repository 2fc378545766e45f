// Strict parsing of the `vehicle` section (README "Vehicle" keys) and its resolved form.
#include <gtest/gtest.h>

#include "pneushield/core/error.hpp"
#include "pneushield/vehicle/train_config.hpp"

namespace pneushield::vehicle {
namespace {

std::string ErrorOf(const nlohmann::json& section) {
  try {
    ParseTrainParams(section, "vehicle");
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

TEST(TrainConfig, EmptySectionIsTheDefaultAndResolvesWithEveryKey) {
  const TrainParams p = ParseTrainParams(nlohmann::json::object());
  const nlohmann::json resolved = ToJson(p);
  EXPECT_EQ(resolved, ToJson(TrainParams{}));
  EXPECT_EQ(resolved["intercar"]["element"], "none");
  EXPECT_EQ(resolved["travel_direction"], "forward");
  EXPECT_TRUE(resolved["intercar"]["joint_lever_m"].is_null());
  EXPECT_EQ(resolved["track"]["spectrum"], "german_high");
  EXPECT_DOUBLE_EQ(resolved["carbody"]["mass_kg"].get<double>(), 40840.0);
  EXPECT_DOUBLE_EQ(resolved["secondary"]["yaw_damper"]["series_k_N_per_m"].get<double>(), 8.82e6);
}

TEST(TrainConfig, ReReadingTheResolvedSectionGivesTheSameParams) {
  const nlohmann::json section = nlohmann::json::parse(R"({
    "cars": ["T", "M", "M", "T"], "car_length_m": 24.5, "travel_direction": "backward",
    "bogie": {"motor_scale_inertia": false, "semi_distance_m": 8.5},
    "contact": {"conicity": 0.15, "f23_N_m": 1200, "gravitational_stiffness": true},
    "primary": {"vertical_damper": {"series_k_N_per_m": 5e6}},
    "secondary": {"lateral_damper": {"series_k_N_per_m": 6e6, "count": 1},
                  "yaw_damper": {"law": "bilinear"}},
    "intercar": {"joint_lever_m": 13.0, "element": "windshield",
                 "windshield": {"subunit_count": 2, "subunit_positions_m": [[1.0, 2.0], [-1.0, 2.0]],
                                "subunit": {"refill_time_constant_s": 20}},
                 "dampers": [{"position_m": [0.5, 2.5], "direction": "y", "law": "linear",
                              "damping_Ns_per_m": 1e5}]},
    "track": {"spectrum": "german_low", "seed": 3}
  })");
  const TrainParams p = ParseTrainParams(section);
  EXPECT_EQ(p.cars.size(), 4u);
  EXPECT_EQ(p.travel, TravelDirection::kBackward);
  EXPECT_EQ(*p.intercar.joint_lever_m, 13.0);
  EXPECT_EQ(p.intercar.element, IntercarElement::kWindshield);
  EXPECT_EQ(p.intercar.windshield.subunit.refill_time_constant_s, 20.0);
  EXPECT_EQ(p.intercar.windshield.subunit.orifice_diameter_m, 1.049e-3);  // the train default kept
  EXPECT_EQ(p.intercar.dampers.size(), 1u);
  EXPECT_EQ(p.intercar.dampers[0].direction, 'y');
  EXPECT_EQ(p.intercar.dampers[0].damper.law, DamperLaw::kLinear);
  EXPECT_EQ(p.secondary.yaw_damper.law, DamperLaw::kBilinear);
  EXPECT_EQ(p.track["seed"], 3);
  const nlohmann::json resolved = ToJson(p);
  EXPECT_EQ(ToJson(ParseTrainParams(resolved)), resolved);
}

TEST(TrainConfig, BadInputGivesTheExactMessage) {
  EXPECT_EQ(ErrorOf({{"carbody", {{"mass_kg", -1}}}}), "vehicle.carbody.mass_kg = -1: must be > 0");
  EXPECT_EQ(ErrorOf({{"travel_direction", "sideways"}}),
            "vehicle.travel_direction = \"sideways\": unknown direction (valid: forward = the first car leads, "
            "backward = the last)");
  EXPECT_EQ(ErrorOf({{"intercar", {{"element", "magnets"}}}}),
            "vehicle.intercar.element = \"magnets\": unknown element (valid: none, linear_windshield, windshield, "
            "dampers)");
  EXPECT_EQ(ErrorOf({{"carbody", {{"colour", "red"}}}}),
            "vehicle.carbody.colour: unknown key (valid here: mass_kg, inertia_kg_m2, cg_height_m, floor_height_m)");
  EXPECT_EQ(ErrorOf({{"bogie", {{"inertia_kg_m2", {1, 2}}}}}),
            "vehicle.bogie.inertia_kg_m2 = [1,2]: must be an array of 3 numbers");
  EXPECT_EQ(ErrorOf({{"intercar", {{"dampers", {{{"direction", "z"}}}}}}}),
            "vehicle.intercar.dampers[0].direction = \"z\": must be \"x\" or \"y\"");
  EXPECT_EQ(ErrorOf({{"intercar", {{"dampers", {{{"colour", 1}}}}}}}),
            "vehicle.intercar.dampers[0].colour: unknown key (valid here: law, series_stiffness_N_per_m, "
            "damping_Ns_per_m, blowoff_velocity_m_per_s, post_blowoff_damping_Ns_per_m, force_velocity_table)");
  EXPECT_EQ(ErrorOf({{"intercar", {{"windshield", {{"subunit", {{"aux_volume_m3", 0}}}}}}}}),
            "vehicle.intercar.windshield.subunit.aux_volume_m3 = 0: must be > 0");
  EXPECT_EQ(ErrorOf({{"secondary", {{"yaw_damper", {{"law", "table"}}}}}}),
            "vehicle.secondary.yaw_damper.law = \"table\": unknown yaw-damper law (valid: linear, bilinear)");
  EXPECT_EQ(ErrorOf({{"wheelset", {{"mass_kg", "heavy"}}}}),
            "vehicle.wheelset.mass_kg = \"heavy\": must be a number, got string");
  EXPECT_EQ(ErrorOf({{"intercar", {{"element", "windshield"}, {"windshield", {{"subunit_positions_m", {{0, 2}}}}}}}}),
            "vehicle.intercar.windshield.subunit_positions_m: 1 positions for subunit_count = 12: must give one "
            "[y, z] per subunit");
}

}  // namespace
}  // namespace pneushield::vehicle
