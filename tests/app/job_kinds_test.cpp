// The job-kind registry: one entry per config kind, in config's order, each complete; config's
// variant rules and the registry agree.
#include "pneushield/app/job_kinds.hpp"

#include <gtest/gtest.h>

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
    if (kind.takes_variants()) with_variants.push_back(kind.name);
  EXPECT_EQ(with_variants, KindsWithVariants());
  EXPECT_EQ(with_variants, (std::vector<std::string>{"characterize", "vehicle"}));
}

TEST(JobKinds, UnknownKindNamesTheValidOnes) {
  EXPECT_EQ(&FindJobKind("fit"), &JobKinds()[3]);
  try {
    (void)FindJobKind("optimise");
    FAIL() << "no InputError";
  } catch (const InputError& error) {
    EXPECT_STREQ(error.what(),
                 "kind = \"optimise\": unknown kind (valid: simulate, characterize, loops, fit, design, explore, vehicle)");
  }
}

}  // namespace
}  // namespace pneushield
