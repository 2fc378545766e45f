#include "pneushield/core/enum_names.hpp"

#include <gtest/gtest.h>

#include "input_error_message.hpp"
#include "pneushield/model/windshield.hpp"
#include "pneushield/report/progress.hpp"
#include "pneushield/sim/periodic_steady_state.hpp"

namespace pneushield {
namespace {

enum class Colour { kRed, kGreen, kBlue };
constexpr EnumName<Colour> kColourNames[] = {{Colour::kRed, "red"}, {Colour::kGreen, "green"}};

TEST(EnumNames, RoundTripAndErrorsListTheValidNames) {
  EXPECT_EQ(EnumFromString(kColourNames, "green", "colour"), Colour::kGreen);
  EXPECT_EQ(EnumToString(kColourNames, Colour::kRed), "red");
  EXPECT_EQ(EnumNameList(kColourNames), "red, green");
  EXPECT_EQ(testing::InputErrorMessage([] { EnumFromString(kColourNames, "Red", "colour"); }),
            "unknown colour 'Red' (valid: red, green)");
  EXPECT_EQ(testing::InputErrorMessage([] { EnumFromString(kColourNames, "x", "colour", "paint.colour"); }),
            "paint.colour = \"x\": unknown colour (valid: red, green)");
  // An enumerator missing from its table is a broken invariant.
  EXPECT_DEATH(EnumToString(kColourNames, Colour::kBlue), "internal check failed: .*missing from its name table");
}

TEST(EnumNames, ProjectEnumsRoundTrip) {
  for (ExcitationMode m : {ExcitationMode::kLongitudinal, ExcitationMode::kYaw})
    EXPECT_EQ(ExcitationModeFromString(ToString(m)), m);
  for (PssMethod m : {PssMethod::kShooting, PssMethod::kCycling}) EXPECT_EQ(PssMethodFromString(ToString(m)), m);
  EXPECT_EQ(ProgressModeFromString("jsonl"), ProgressMode::kJsonLines);
  EXPECT_EQ(testing::InputErrorMessage([] { ProgressModeFromString("loud"); }), "unknown progress mode 'loud' (valid: auto, jsonl, quiet)");
}

}  // namespace
}  // namespace pneushield
