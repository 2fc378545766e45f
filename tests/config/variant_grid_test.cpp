// Variant grids: `variants` as the Cartesian product of values of dotted keys, expanded in place into
// list-form variants ({"label", "set"}), the first grid key varying slowest, labels from a template.
#include <gtest/gtest.h>

#include <filesystem>
#include <string>
#include <vector>

#include "input_error_message.hpp"
#include "pneushield/app/config_keys.hpp"
#include "pneushield/app/job_kinds.hpp"
#include "pneushield/app/jobs.hpp"
#include "pneushield/config/experiment.hpp"
#include "pneushield/core/error.hpp"

namespace pneushield {
namespace {

using testing::InputErrorMessage;

const std::filesystem::path kSource = PNEUSHIELD_SOURCE_DIR;

// A vehicle config whose `variants` is the given JSON text, read as a config file is (key order kept).
ExperimentConfig VehicleWithVariants(const std::string& variants) {
  return ParseExperiment(ParseExperimentText(R"({"kind": "vehicle", "variants": )" + variants + "}"));
}

std::string VehicleError(const std::string& variants) {
  return InputErrorMessage([&] {
    const ExperimentConfig config = VehicleWithVariants(variants);
    CheckVariantGridKeys(config);
  });
}

// The brief's 3 x 2 x 2 grid, its keys written out of alphabetical order: the expansion follows the
// order written, like nested loops (conicity outermost, element innermost).
TEST(VariantGrid, ExpandsToTheProductInTheOrderWrittenWithFormattedLabels) {
  const ExperimentConfig config = VehicleWithVariants(R"({
      "grid": {"vehicle.contact.conicity": [0.01, 0.03, 0.05],
               "vehicle.secondary.yaw_damper.law": ["linear", "bilinear"],
               "vehicle.intercar.element": ["none", "windshield"]},
      "label": "{vehicle.intercar.element} {vehicle.secondary.yaw_damper.law} λ={vehicle.contact.conicity}"})");
  const std::vector<double> conicities = {0.01, 0.03, 0.05};
  const std::vector<std::string> conicity_texts = {"0.01", "0.03", "0.05"};
  const std::vector<std::string> laws = {"linear", "bilinear"}, elements = {"none", "windshield"};
  ASSERT_EQ(config.variants.size(), 12u);
  std::size_t k = 0;
  for (std::size_t c = 0; c < 3; ++c)
    for (const std::string& law : laws)
      for (const std::string& element : elements) {
        const Variant& v = config.variants[k++];
        EXPECT_EQ(v.label, element + " " + law + " λ=" + conicity_texts[c]);
        const nlohmann::json expected = {{"set",
                                          {{"vehicle.contact.conicity", conicities[c]},
                                           {"vehicle.secondary.yaw_damper.law", law},
                                           {"vehicle.intercar.element", element}}}};
        EXPECT_EQ(v.overrides, expected) << v.label;
      }
  ASSERT_EQ(config.variant_grids.size(), 1u);
  EXPECT_EQ(config.variant_grids[0].path, "variants.grid");
  EXPECT_EQ(config.variant_grids[0].keys,
            (std::vector<std::string>{"vehicle.contact.conicity", "vehicle.secondary.yaw_damper.law", "vehicle.intercar.element"}));
  EXPECT_NO_THROW(CheckVariantGridKeys(config));
  // The resolved config holds the expanded list, which reads back to the same variants.
  const ExperimentConfig again = ParseExperiment(config.Resolved());
  ASSERT_EQ(again.variants.size(), 12u);
  for (std::size_t i = 0; i < 12; ++i) {
    EXPECT_EQ(again.variants[i].label, config.variants[i].label);
    EXPECT_EQ(again.variants[i].overrides, config.variants[i].overrides);
  }
}

TEST(VariantGrid, ArrayFormKeepsItsOrderAndTakesDisplayLabels) {
  const ExperimentConfig config = VehicleWithVariants(R"({"grid": [
      {"key": "vehicle.intercar.element", "values": ["none", "windshield"], "labels": ["TW", "DW"]},
      {"key": "analysis.speeds_km_h", "values": [200, 300]}]})");
  // No label template: "key=value, key=value", with the display labels.
  const std::vector<std::string> labels = {"vehicle.intercar.element=TW, analysis.speeds_km_h=200",
                                           "vehicle.intercar.element=TW, analysis.speeds_km_h=300",
                                           "vehicle.intercar.element=DW, analysis.speeds_km_h=200",
                                           "vehicle.intercar.element=DW, analysis.speeds_km_h=300"};
  ASSERT_EQ(config.variants.size(), labels.size());
  for (std::size_t i = 0; i < labels.size(); ++i) {
    EXPECT_EQ(config.variants[i].label, labels[i]);
    EXPECT_EQ(config.variants[i].overrides["set"]["vehicle.intercar.element"], i < 2 ? "none" : "windshield");
    EXPECT_EQ(config.variants[i].overrides["set"]["analysis.speeds_km_h"], i % 2 ? 300 : 200);
  }
}

TEST(VariantGrid, ValuesInLabelsReadTheShortestWay) {
  EXPECT_EQ(GridValueText(0.03), "0.03");
  EXPECT_EQ(GridValueText(0.1), "0.1");
  EXPECT_EQ(GridValueText(1e-5), "1e-05");
  EXPECT_EQ(GridValueText(30.0), "30");
  EXPECT_EQ(GridValueText(nlohmann::json::parse("300")), "300");
  EXPECT_EQ(GridValueText(0.1 + 0.2), "0.30000000000000004");  // reads back as the same double
  EXPECT_EQ(GridValueText("bilinear"), "bilinear");
  EXPECT_EQ(GridValueText(true), "true");
  EXPECT_EQ(GridValueText(false), "false");
  EXPECT_EQ(GridValueText(nlohmann::json::parse("[200, 300]")), "[200,300]");
}

TEST(VariantGrid, CombinesWithAListExpandingInPlace) {
  const ExperimentConfig config = VehicleWithVariants(R"([
      {"label": "base"},
      {"grid": {"vehicle.secondary.yaw_damper.law": ["linear", "bilinear"], "vehicle.intercar.element": ["none", "windshield"]},
       "label": "{vehicle.intercar.element}/{vehicle.secondary.yaw_damper.law}",
       "set": {"vehicle.contact.conicity": 0.1}, "analysis": {"speeds_km_h": [250]}},
      {"label": "last", "set": {"vehicle.intercar.element": "dampers"}}])");
  const std::vector<std::string> labels = {"base", "none/linear", "windshield/linear", "none/bilinear",
                                           "windshield/bilinear", "last"};
  ASSERT_EQ(config.variants.size(), labels.size());
  for (std::size_t i = 0; i < labels.size(); ++i) EXPECT_EQ(config.variants[i].label, labels[i]);
  EXPECT_EQ(config.variants[0].overrides, nlohmann::json::object());
  // Every variant of the grid carries the element's own overrides and `set` beside its grid values.
  EXPECT_EQ(config.variants[3].overrides,
            (nlohmann::json{{"analysis", {{"speeds_km_h", {250}}}},
                            {"set", {{"vehicle.contact.conicity", 0.1}, {"vehicle.secondary.yaw_damper.law", "bilinear"},
                                     {"vehicle.intercar.element", "none"}}}}));
  EXPECT_EQ(config.variants[5].overrides, (nlohmann::json{{"set", {{"vehicle.intercar.element", "dampers"}}}}));
  ASSERT_EQ(config.variant_grids.size(), 1u);
  EXPECT_EQ(config.variant_grids[0].path, "variants[1].grid");
}

TEST(VariantGrid, RefusesBadGridsNamingTheKey) {
  // A key of no key table: named with its grid path, and the section's valid keys listed.
  const std::string unknown = VehicleError(R"({"grid": {"vehicle.contact.conicty": [0.01, 0.03]}})");
  EXPECT_EQ(unknown.rfind("variants.grid.vehicle.contact.conicty: unknown key of section vehicle.contact (valid here: "
                          "geometry, conicity, ",
                          0),
            0u)
      << unknown;
  EXPECT_EQ(VehicleError(R"([{"label": "a"}, {"grid": {"vehicle.intercar.elemnt": ["none"]}}])")
                .rfind("variants[1].grid.vehicle.intercar.elemnt: unknown key of section vehicle.intercar (valid here: ", 0),
            0u);
  EXPECT_EQ(VehicleError(R"({"grid": {"contact.conicity": [0.01]}})"),
            "variants.grid.contact.conicity: section contact is not read by kind \"vehicle\"");
  EXPECT_EQ(VehicleError(R"({"grid": {"vehicle.contact.conicity": []}})"),
            "variants.grid.vehicle.contact.conicity = []: must list at least one value");
  EXPECT_EQ(VehicleError(R"({"grid": {"vehicle.contact.conicity": 0.01}})"),
            "variants.grid.vehicle.contact.conicity = 0.01: must be an array of values");
  EXPECT_EQ(VehicleError(R"({"grid": {"vehicle.contact.conicity": [0.01, 0.03], "vehicle.intercar.element": ["none"]},
                             "label": "{vehicle.foo} {vehicle.contact.conicity}"})"),
            "variants.label: placeholder {vehicle.foo} names no grid key (grid keys: vehicle.contact.conicity, "
            "vehicle.intercar.element)");
  EXPECT_EQ(VehicleError(R"({"grid": {"vehicle.contact.conicity": [0.01]}, "label": "lambda {vehicle.contact.conicity"})"),
            "variants.label = \"lambda {vehicle.contact.conicity\": '{' without '}' (write {{ for a brace)");
  // Labels must tell the variants apart.
  EXPECT_EQ(VehicleError(R"({"grid": {"vehicle.contact.conicity": [0.01, 0.03], "vehicle.intercar.element": ["none", "windshield"]},
                             "label": "{vehicle.intercar.element}"})"),
            "variants.label: two variants are labelled \"none\" (variants 0 and 2 of the expanded list); the label "
            "must name every grid key that varies");
  EXPECT_EQ(VehicleError(R"([{"label": "vehicle.contact.conicity=0.01"}, {"grid": {"vehicle.contact.conicity": [0.01]}}])"),
            "variants[1].label: two variants are labelled \"vehicle.contact.conicity=0.01\" (variants 0 and 1 of the "
            "expanded list); the label must name every grid key that varies");
  EXPECT_EQ(VehicleError(R"({"grid": {"kind": ["fit"]}})"), "variants.grid.kind: not overridable in a variant");
  EXPECT_EQ(VehicleError(R"({"grid": {"vehicle.contact.conicity": [0.01]}, "set": {"vehicle.contact.conicity": 0.1}})"),
            "variants.set.vehicle.contact.conicity: also a grid key (give it in one place)");
  EXPECT_EQ(VehicleError(R"({"grid": [{"key": "vehicle.contact.conicity", "values": [0.01], "labels": ["a", "b"]}]})"),
            "variants.grid.vehicle.contact.conicity: labels = [\"a\",\"b\"]: must be an array of 1 strings, one per value");
  EXPECT_EQ(VehicleError(R"({"grid": [{"key": "vehicle.contact.conicity", "vals": [0.01]}]})"),
            "variants.grid[0] = {\"key\":\"vehicle.contact.conicity\",\"vals\":[0.01]}: must be an object {\"key\": "
            "\"dotted.key\", \"values\": [...], \"labels\": [...] (optional)}");
  EXPECT_EQ(VehicleError(R"({"grid": {}})"), "variants.grid: a grid needs at least one key");
  // A kind without variants refuses a grid as it refuses a list.
  EXPECT_EQ(InputErrorMessage([] {
              ParseExperiment(ParseExperimentText(R"({"kind": "design", "variants": {"grid": {"name": ["a", "b"]}}})"));
            }),
            "variants: kind \"design\" does not use variants (kinds that do: characterize, vehicle, contact)");
}

// The job runs the expanded variants: a typo below a section the key tables declare fails before any
// work, naming the grid; and even without that check the variant's own config would not parse.
TEST(VariantGrid, ValidateRefusesAnUnknownGridKeyNamingIt) {
  const ExperimentConfig config =
      VehicleWithVariants(R"({"grid": {"analysis.time_domain.duraton_s": [5, 10]}, "label": "{analysis.time_domain.duraton_s} s"})");
  EXPECT_EQ(InputErrorMessage([&] { ValidateExperiment(config); })
                .rfind("variants.grid.analysis.time_domain.duraton_s: unknown key of section analysis.time_domain (valid "
                       "here: enabled, duration_s, ",
                       0),
            0u);
  const std::string job_message = InputErrorMessage([&] { FindJobKind("vehicle").validate(config); });
  EXPECT_NE(job_message.find("analysis.time_domain.duraton_s: unknown key"), std::string::npos) << job_message;
}

TEST(VariantGrid, WorksForEveryKindWithVariants) {
  const std::vector<std::pair<std::string, std::string>> grids = {
      {"characterize", R"({"grid": {"windshield.subunit_count": [1, 5]}, "label": "{windshield.subunit_count} variant"})"},
      {"vehicle", R"({"grid": {"vehicle.contact.conicity": [0.05, 0.1]}, "label": "{vehicle.contact.conicity} variant"})"},
      {"contact", R"({"grid": {"contact.rail_inclination": [0.025, 0.05]}, "label": "{contact.rail_inclination} variant"})"}};
  ASSERT_EQ(grids.size(), KindsWithVariants().size());
  for (const auto& [kind, grid] : grids) {
    EXPECT_NE(std::find(KindsWithVariants().begin(), KindsWithVariants().end(), kind), KindsWithVariants().end());
    const ExperimentConfig config = ParseExperiment(ParseExperimentText(
        R"({"kind": ")" + kind + R"(", "excitation": {"frequencies_Hz": [1], "amplitudes_m": [0.001]}, "variants": )" + grid + "}"));
    ASSERT_EQ(config.variants.size(), 2u) << kind;
    EXPECT_NO_THROW(CheckVariantGridKeys(config)) << kind;
    const std::string first_key = config.variant_grids[0].keys[0];
    EXPECT_EQ(config.variants[1].label, GridValueText(config.variants[1].overrides["set"][first_key]) + " variant");
  }
}

// The shipped hunting experiments, once hand-written lists, are grids now: they expand to exactly the
// old variants (labels, settings, order), so their results and resolved configs stay as they were.
nlohmann::json Variant_(const std::string& label, const std::string& element, const std::string& law, const char* key,
                        const nlohmann::json& value) {
  return {{"label", label},
          {"set", {{"vehicle.intercar.element", element}, {"vehicle.secondary.yaw_damper.law", law}, {key, value}}}};
}

void ExpectVariants(const ExperimentConfig& config, const nlohmann::json& oracle) {
  ASSERT_EQ(config.variants.size(), oracle.size());
  for (std::size_t i = 0; i < oracle.size(); ++i) {
    EXPECT_EQ(config.variants[i].label, oracle[i]["label"].get<std::string>()) << i;
    EXPECT_EQ(config.variants[i].overrides, (nlohmann::json{{"set", oracle[i]["set"]}})) << i;
  }
  EXPECT_EQ(config.Resolved()["variants"], oracle);
  EXPECT_NO_THROW(CheckVariantGridKeys(config));
}

TEST(VariantGrid, HuntingExperimentExpandsToTheOldList) {
  // The 24 variants the experiment listed by hand, in its order.
  nlohmann::json oracle = nlohmann::json::array();
  for (const auto& [element, tag] : {std::pair<std::string, std::string>{"none", "TW"}, {"windshield", "DW"}})
    for (const std::string law : {"linear", "bilinear"})
      for (const auto& [lambda, text] : {std::pair<double, const char*>{0.01, "0.01"}, {0.02, "0.02"}, {0.03, "0.03"},
                                         {0.05, "0.05"}, {0.08, "0.08"}, {0.1, "0.1"}})
        oracle.push_back(Variant_(tag + " " + law + " lambda " + text, element, law, "vehicle.contact.conicity", lambda));
  ASSERT_EQ(oracle.size(), 24u);
  EXPECT_EQ(oracle[0]["label"], "TW linear lambda 0.01");
  EXPECT_EQ(oracle[23]["label"], "DW bilinear lambda 0.1");
  ExpectVariants(LoadExperiment(kSource / "experiments/vehicle_carbody_hunting.json"), oracle);
}

TEST(VariantGrid, HuntingProfilesExperimentExpandsToTheOldList) {
  const nlohmann::json oracle = {
      Variant_("TW bilinear DE", "none", "bilinear", "vehicle.track.spectrum", "german_high"),
      Variant_("DW bilinear DE", "windshield", "bilinear", "vehicle.track.spectrum", "german_high"),
      Variant_("ID bilinear DE", "dampers", "bilinear", "vehicle.track.spectrum", "german_high"),
      Variant_("TW linear DE", "none", "linear", "vehicle.track.spectrum", "german_high"),
      Variant_("DW linear DE", "windshield", "linear", "vehicle.track.spectrum", "german_high"),
      Variant_("ID linear DE", "dampers", "linear", "vehicle.track.spectrum", "german_high"),
      Variant_("TW bilinear CN", "none", "bilinear", "vehicle.track.spectrum", "tbt3352"),
      Variant_("DW bilinear CN", "windshield", "bilinear", "vehicle.track.spectrum", "tbt3352"),
      Variant_("ID bilinear CN", "dampers", "bilinear", "vehicle.track.spectrum", "tbt3352"),
      Variant_("TW linear CN", "none", "linear", "vehicle.track.spectrum", "tbt3352"),
      Variant_("DW linear CN", "windshield", "linear", "vehicle.track.spectrum", "tbt3352"),
      Variant_("ID linear CN", "dampers", "linear", "vehicle.track.spectrum", "tbt3352")};
  ExpectVariants(LoadExperiment(kSource / "experiments/vehicle_carbody_hunting_profiles.json"), oracle);
}

}  // namespace
}  // namespace pneushield
