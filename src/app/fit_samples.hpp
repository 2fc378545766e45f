#pragma once
// A fit's estimate and covariance (a fit run's fit.json, or a fit config run in-process) and the Latin-
// hypercube samples of its fitted parameters: what the uncertainty job and the ride design's robust
// objective (design.target.robust) both draw on. The fitted parameters are physical properties of the
// subunit type (discharge coefficient, polytropic exponent, effective-area slope), so a sample replaces
// them in any windshield's subunit.
#include <cstdint>
#include <filesystem>
#include <limits>
#include <string>
#include <vector>

#include "pneushield/config/experiment.hpp"
#include "pneushield/fit/fit_config.hpp"
#include "pneushield/io/data_section.hpp"
#include "pneushield/model/windshield.hpp"

namespace pneushield {

// The fit: its config (the rig's model, the free parameters, the residual options) and its estimate.
struct FitSource {
  ExperimentConfig config;
  FitSpec spec;
  std::vector<double> values;      // natural units, one per free parameter
  std::vector<double> covariance;  // fitted coordinates, P x P row-major
  std::vector<std::string> coordinate_names;
  double rms_residual_N = std::numeric_limits<double>::quiet_NaN();
  double independent_fraction = 1.0;  // effective points / residuals of the fit
  int phase_points = 0;               // per rig test
  int conditions = 0;
  bool converged = true;
  std::vector<std::string> data_files;
};

struct FitConfig {
  ExperimentConfig config;
  FitSpec spec;
  DataSection data;  // with_data only
};

// The fit's config file; its errors name `key` (the config key that points at it, e.g.
// "uncertainty.fit_experiment") and the file.
FitConfig LoadFitConfig(const std::filesystem::path& file, const std::string& key, bool with_data);
// "ln(name)" or "name/scale": the fitted coordinate of a free parameter, as fit.json names it.
std::string CoordinateName(const FreeParameter& p);
// From fit.json and the config.resolved.json of its run; errors name <section>.fit_result.
FitSource ReadFitResult(const std::string& fit_json, const std::string& section);
// Runs the fit config in-process, as `pneushield fit` would (without its outputs); errors name
// <section>.fit_experiment.
FitSource RunFit(const std::string& fit_config, const std::string& section, int threads);

// `count` Latin-hypercube samples (seeded) of the fitted coordinates in the fit's covariance, mapped back
// to natural units: [sample][free parameter]. covariance_scale multiplies the covariance (0: every sample
// is the estimate). Throws NumericalError when the covariance is not positive definite.
std::vector<std::vector<double>> FittedParameterSamples(const FitSource& fit, int count, std::uint64_t seed,
                                                        double covariance_scale = 1.0);
// `windshield` with the fit's free parameters set to `values` (natural units) in its subunit.
WindshieldParams WithFittedValues(const WindshieldParams& windshield, const std::vector<FreeParameter>& free,
                                  const std::vector<double>& values);

}  // namespace pneushield
