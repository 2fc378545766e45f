#include "pneushield/config/experiment.hpp"

#include <gtest/gtest.h>

#include "pneushield/core/error.hpp"

namespace pneushield {
namespace {

nlohmann::json Config(const std::string& kind) {
  return {{"kind", kind},
          {"excitation", {{"frequencies_Hz", {1.0}}, {"amplitudes_m", {0.001}}}},
          {"variants", {{{"label", "five"}, {"windshield", {{"subunit_count", 5}}}}}}};
}

std::string InputErrorMessage(const nlohmann::json& config) {
  try {
    ParseExperiment(config);
  } catch (const InputError& error) {
    return error.what();
  }
  return "(no error)";
}

TEST(Experiment, VariantsAreRefusedByKindsThatWouldIgnoreThem) {
  ASSERT_EQ(KindsWithVariants(), (std::vector<std::string>{"characterize", "vehicle", "contact"}));
  EXPECT_EQ(ParseExperiment(Config("characterize")).variants.size(), 1u);
  for (const std::string kind : {"simulate", "loops", "fit", "design", "explore"}) {
    EXPECT_EQ(InputErrorMessage(Config(kind)),
              "variants: kind \"" + kind + "\" does not use variants (kinds that do: characterize, vehicle, contact)");
    nlohmann::json empty = Config(kind);
    empty["variants"] = nlohmann::json::array();  // given is refused, even empty: it does nothing
    EXPECT_EQ(InputErrorMessage(empty),
              "variants: kind \"" + kind + "\" does not use variants (kinds that do: characterize, vehicle, contact)");
  }
}

// The top-level key table: each rule's message.
TEST(ExperimentTopKeys, EachRuleNamesTheKeyTheValueAndTheRule) {
  EXPECT_EQ(InputErrorMessage({{"name", "x"}}), "kind: required key is missing");
  EXPECT_EQ(InputErrorMessage({{"kind", "optimise"}}),
            "kind = \"optimise\": unknown kind (valid: simulate, characterize, loops, fit, design, explore, vehicle, contact, uncertainty)");
  EXPECT_EQ(InputErrorMessage({{"kind", "loops"}, {"model", "spring"}}),
            "model = \"spring\": unknown model family (valid: windshield, maxwell)");
  EXPECT_EQ(InputErrorMessage({{"kind", "loops"}, {"name", 3}}), "name = 3: must be a string, got number");
  EXPECT_EQ(InputErrorMessage({{"kind", "fit"}, {"fit", {1, 2}}}), "fit = [1,2]: must be an object");
  EXPECT_EQ(InputErrorMessage({{"kind", "loops"}, {"solvr", nlohmann::json::object()}}),
            "solvr: unknown key (valid here: kind, name, description, model, windshield, damper, excitation, "
            "solver, output, variants, data, fit, design, explore, simulate, vehicle, analysis, contact, uncertainty)");
  nlohmann::json variant = Config("characterize");
  variant["variants"][0]["kind"] = "fit";
  EXPECT_EQ(InputErrorMessage(variant), "variants[0].kind: unknown or not overridable key");
}

// What the table writes re-reads to the same experiment; empty name and description stay out.
TEST(ExperimentTopKeys, ResolvedHoldsTheGivenSectionsAndReReads) {
  nlohmann::json config = Config("characterize");
  config["model"] = "maxwell";
  config["design"] = {{"anything", 1}};
  const nlohmann::json resolved = ParseExperiment(config).Resolved();
  EXPECT_FALSE(resolved.contains("name"));
  EXPECT_FALSE(resolved.contains("description"));
  EXPECT_FALSE(resolved.contains("fit"));
  EXPECT_EQ(resolved["design"], config["design"]);
  EXPECT_EQ(resolved["model"], "maxwell");
  EXPECT_EQ(ParseExperiment(resolved).Resolved(), resolved);
}

}  // namespace
}  // namespace pneushield
