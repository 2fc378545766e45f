#pragma once
// The interface between FitParameters (fit/fitter.cpp, in the program) and its Ceres half
// (fit/ceres_fitter.cpp, the module pneushield_fit_ceres.so). The module is opened by the first fit, so
// that Ceres and the libraries behind it (glog, SuiteSparse, LAPACK, gfortran: ~9 ms of start-up)
// load only for fits. The module calls the program back for the model (fit/fit_problem.hpp); the
// program exports its pneushield:: symbols for it (fit/program_symbols.list).
#include <cstddef>
#include <cstring>
#include <vector>

#include "pneushield/build_info.hpp"
#include "pneushield/fit/fitter.hpp"

namespace pneushield {

struct CeresFitBackend {
  // Raised when this interface changes; with the build's version and commit and the sizes of the
  // types it passes, a module from another build is refused instead of misread.
  static constexpr int kInterfaceVersion = 1;

  using FitFunction = FitResult (*)(const FitModel&, const std::vector<FreeParameter>&,
                                    const std::vector<FitCondition>&, const FitOptions&);

  int interface_version = 0;
  const char* version = "";
  const char* git_commit = "";
  std::size_t sizes[6] = {};
  FitFunction fit = nullptr;  // validated input (FitParameters checks it before)

  static CeresFitBackend OfThisBuild(FitFunction fit) {
    CeresFitBackend backend;
    backend.interface_version = kInterfaceVersion;
    backend.version = build_info::kVersion;
    backend.git_commit = build_info::GitCommit();
    const std::size_t sizes[6] = {sizeof(FitModel),     sizeof(FreeParameter), sizeof(FitCondition),
                                  sizeof(FitOptions),   sizeof(FitResult),     sizeof(ResidualEvaluation)};
    for (int i = 0; i < 6; ++i) backend.sizes[i] = sizes[i];
    backend.fit = fit;
    return backend;
  }
  bool SameBuildAs(const CeresFitBackend& other) const {
    if (interface_version != other.interface_version) return false;
    if (std::strcmp(version, other.version) != 0 || std::strcmp(git_commit, other.git_commit) != 0) return false;
    for (int i = 0; i < 6; ++i)
      if (sizes[i] != other.sizes[i]) return false;
    return true;
  }
};

// Opens the module on the first call. InputError when it is not installed, cannot be loaded or
// is from another build.
const CeresFitBackend& CeresFit();

}  // namespace pneushield

// The module's one exported function.
extern "C" const pneushield::CeresFitBackend* pneushield_ceres_fit_backend();
