#pragma once
// fit.json: the fit result as JSON (values in SI, names as the config keys). Layout:
//   parameters.<name>: value, std_error, ci95_lower, ci95_upper, initial, lower, upper, at_bound,
//                      coordinate ("log" | "linear")      (null where a value is unavailable)
//   correlation: {parameters: [...], matrix: [[...]]}; covariance: {available, rank_deficient,
//                message, coordinates, matrix (fitted coordinates)}
//   cost, rms_residual_N, residual_variance, degrees_of_freedom, residual_count, effective_points
//   conditions[]: label, frequency_Hz, amplitude_m, r_squared, rms_residual_N, cost, force_offset_N,
//                 simulated, message, measured{...}, fitted{...} (k_storage, k_loss, c_eq, energy)
//   solver: iterations, termination, message, converged; simulations: total, failures, periods
//   multistart: count, best_start, final_costs, cost_spread, starts[...]
//   identifiability: singular_values, condition_number, weakest_direction[], weakest_direction_text,
//                    weakest_direction_std_error, rank, rank_deficient, identifiable, involved, warnings
//   fit_quality ("good" | "poor"), warnings[]
#include <nlohmann/json.hpp>

#include "pneushield/fit/fitter.hpp"

namespace pneushield {

nlohmann::json FitResultToJson(const FitResult& result);
nlohmann::json MetricsToJson(const LoopMetrics& metrics);

}  // namespace pneushield
