// Libraries opened on first use (src/core/shared_library.hpp): clear errors, and the start-up they
// keep out of every command.
#include "core/shared_library.hpp"

#include <gtest/gtest.h>
#include <link.h>

#include <cmath>
#include <set>
#include <string>

#include "cli/cli_support.hpp"
#include "fit/ceres_backend.hpp"
#include "fmi/archive_libraries.hpp"
#include "input_error_message.hpp"
#include "pneushield/core/error.hpp"

namespace pneushield {
namespace {

// Libraries only fits (Ceres, linked into the fit module, and its chain) and FMU commands (libzip,
// libxml2, and the libcrypto libzip pulls in) need.
const char* const kOnDemandLibraries[] = {"libceres", "libglog", "libcholmod", "liblapack", "libgfortran",
                                          "libzip",   "libxml2", "libicuuc",   "libcrypto"};

std::set<std::string> LoadedObjects() {
  std::set<std::string> names;
  dl_iterate_phdr(
      [](dl_phdr_info* info, size_t, void* data) {
        if (info->dlpi_name && *info->dlpi_name) static_cast<std::set<std::string>*>(data)->insert(info->dlpi_name);
        return 0;
      },
      &names);
  return names;
}

bool AnyContains(const std::set<std::string>& names, const std::string& part) {
  for (const auto& n : names)
    if (n.find(part) != std::string::npos) return true;
  return false;
}

// Taken before main, so no test (in whatever order) has opened anything yet.
const std::set<std::string> kLoadedAtStart = LoadedObjects();

TEST(SharedLibrary, MissingLibraryNamesItAndWhatNeedsIt) {
  const std::string message = testing::InputErrorMessage([] { SharedLibrary("libpneushield_no_such_library.so.7", "testing the loader"); });
  EXPECT_NE(message.find("cannot load libpneushield_no_such_library.so.7, which testing the loader needs"), std::string::npos)
      << message;
}

TEST(SharedLibrary, ResolvesFunctionsAndNamesAMissingSymbol) {
  const SharedLibrary libm("libm.so.6", "testing the loader");
  double (*cosine)(double) = nullptr;
  libm.Resolve(&cosine, "cos");
  EXPECT_EQ(cosine(0.5), std::cos(0.5));
  const std::string message = testing::InputErrorMessage([&] { libm.Symbol("pneushield_no_such_symbol"); });
  EXPECT_NE(message.find("libm.so.6 (needed by testing the loader) does not define pneushield_no_such_symbol"),
            std::string::npos)
      << message;
}

TEST(SharedLibrary, MissingModuleListsWhereItLooked) {
  const std::string message =
      testing::InputErrorMessage([] { FindPneushieldModule("no_such_module.so", "/nonexistent/build/no_such_module.so", "test: the module"); });
  EXPECT_EQ(message.rfind("test: the module no_such_module.so is not installed (looked in ", 0), 0u) << message;
  // Next to the program, its ../lib/pneushield, the build path, the configured install folder.
  EXPECT_NE(message.find(", /nonexistent/build/no_such_module.so, "), std::string::npos) << message;
  EXPECT_NE(message.find("/pneushield/no_such_module.so)"), std::string::npos) << message;
}

TEST(StartUp, LinkingTheCoreLoadsNoFitOrFmuLibraryUntilUsed) {
  for (const char* library : kOnDemandLibraries) EXPECT_FALSE(AnyContains(kLoadedAtStart, library)) << library;
  // First use opens them.
  EXPECT_NE(fmi::Zip().open, nullptr);
  EXPECT_NE(fmi::Xml().read_memory, nullptr);
  EXPECT_NE(CeresFit().fit, nullptr);
  const std::set<std::string> now = LoadedObjects();
  for (const char* library : {"libzip", "libxml2", "libcrypto", "pneushield_fit_ceres.so", "libglog", "libcholmod"})
    EXPECT_TRUE(AnyContains(now, library)) << library;
}

TEST(StartUp, TheProgramLoadsNoFitOrFmuLibraryAtStart) {
  // The dynamic loader lists what the program loads before main, then exits (what ldd does).
  const testing::CliResult listing = testing::RunCli({}, {"LD_TRACE_LOADED_OBJECTS=1"});
  ASSERT_EQ(listing.exit_code, 0) << listing.err;
  ASSERT_NE(listing.out.find("libstdc++"), std::string::npos) << listing.out;
  for (const char* library : kOnDemandLibraries) EXPECT_EQ(listing.out.find(library), std::string::npos) << library;
}

}  // namespace
}  // namespace pneushield
