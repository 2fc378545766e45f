// The job-kind registry: one entry per declared kind (config/experiment_kinds.hpp), in its order, each
// with its run and validate functions; the config reader's rules come from the same declarations.
#include "pneushield/app/job_kinds.hpp"

#include <gtest/gtest.h>

#include "pneushield/config/experiment.hpp"
#include "pneushield/core/error.hpp"

namespace pneushield {
namespace {

TEST(JobKinds, ListExactlyTheConfigKindsInTheirOrder) {
  std::vector<std::string> names;
  for (const auto& kind : JobKinds()) names.push_back(kind.name);
  EXPECT_EQ(names, ExperimentKinds());
}

TEST(JobKinds, EveryEntryIsComplete) {
  for (const auto& kind : JobKinds()) {
    EXPECT_NE(kind.run, nullptr) << kind.name;
    EXPECT_NE(kind.validate, nullptr) << kind.name;
    EXPECT_FALSE(kind.help.empty()) << kind.name;
    EXPECT_EQ(kind.files_key.empty(), kind.files_help.empty()) << kind.name;
    for (const auto& flag : kind.flags) {
      EXPECT_EQ(flag.name.rfind("--", 0), 0u) << kind.name << " " << flag.name;
      EXPECT_NE(flag.assignment.find('='), std::string::npos) << kind.name << " " << flag.name;
    }
  }
}

TEST(JobKinds, VariantsAreTakenByTheKindsConfigLetThrough) {
  std::vector<std::string> with_variants;
  for (const auto& kind : JobKinds())
    if (kind.takes_variants) with_variants.push_back(kind.name);
  EXPECT_EQ(with_variants, KindsWithVariants());
  EXPECT_EQ(with_variants, (std::vector<std::string>{"characterize", "vehicle", "contact"}));
}

// Every section a kind reads is a top-level key the config reader keeps for it.
TEST(JobKinds, TheSectionsAKindReadsAreKeptForItsJob) {
  for (const auto& kind : JobKinds())
    for (const auto& section : kind.sections) {
      nlohmann::json config = {{"kind", kind.name}, {section, {{"probe", 1}}}};
      if (kind.needs_excitation_grid) config["excitation"] = {{"frequencies_Hz", {1.0}}, {"amplitudes_m", {0.001}}};
      EXPECT_EQ(ParseExperiment(config).Resolved()[section], config[section]) << kind.name << " " << section;
    }
}

// Which kinds need an excitation grid comes from their declaration.
TEST(JobKinds, KindsThatNeedAnExcitationGridRefuseAnEmptyOne) {
  for (const auto& kind : JobKinds()) {
    std::string message = "(no error)";
    try {
      (void)ParseExperiment({{"kind", kind.name}});
    } catch (const InputError& error) {
      message = error.what();
    }
    EXPECT_EQ(message, kind.needs_excitation_grid
                           ? "excitation.frequencies_Hz = []: must list at least one frequency for kind \"" + kind.name + "\""
                           : std::string("(no error)"))
        << kind.name;
  }
}

TEST(JobKinds, UnknownKindNamesTheValidOnes) {
  EXPECT_EQ(&FindJobKind("fit"), &JobKinds()[3]);
  try {
    (void)FindJobKind("optimise");
    FAIL() << "no InputError";
  } catch (const InputError& error) {
    EXPECT_STREQ(error.what(),
                 "kind = \"optimise\": unknown kind (valid: simulate, characterize, loops, fit, design, explore, vehicle, contact, uncertainty)");
  }
}

}  // namespace
}  // namespace pneushield
