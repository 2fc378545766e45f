#pragma once
// The `fit` config section (kind "fit"):
//   fit.free.<name>        {"initial": v, "lower": lo, "upper": hi} per free parameter (initial
//                          defaults to the base value); names are windshield.subunit or damper keys
//   fit.loss               "none" | "huber" | "cauchy" | "soft_l1", with fit.loss_scale_N (> 0)
//   fit.jacobian           "sensitivity" (default) | "central"
//   fit.multistart         starts (1: the initial values only); fit.seed for the Latin hypercube
//   fit.max_iterations     Ceres iterations per start
//   fit.weights            "noise" (per-file force noise from preprocessing) | "uniform"
//   fit.excitation         "sinusoid" (measured f, X, phase) | "measured" (averaged measured stroke)
//   fit.force_offset       "per_condition" (a load-cell offset per test, eliminated) | "none"
//   fit.function_tolerance, fit.gradient_tolerance, fit.parameter_tolerance, fit.central_step,
//   fit.max_steps_per_period, fit.max_fallback_periods
// The model family, base parameters and solver options come from the common sections; the
// simulated loop is sampled at the measured loops' phase points (data.preprocess.phase_bins, or a
// multiple), so solver.samples_per_period is not used. Free parameters are listed alphabetically
// (JSON object order) in the outputs.
#include <nlohmann/json.hpp>
#include <vector>

#include "pneushield/config/experiment.hpp"
#include "pneushield/fit/fitter.hpp"

namespace pneushield {

struct FitSpec {
  FitModel model;
  std::vector<FreeParameter> free;  // alphabetical by name (JSON object order)
  FitOptions options;               // residuals.solver = the config's solver section
  FitWeights weights = FitWeights::kNoise;
};

// Strict: unknown keys are InputErrors naming their path and listing the valid keys.
FitSpec ParseFitSpec(const ExperimentConfig& config);
// The fit section with every default filled in (config.resolved.json).
nlohmann::json ToJson(const FitSpec& spec);

}  // namespace pneushield
