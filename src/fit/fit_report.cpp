#include "pneushield/fit/fit_report.hpp"

#include <cmath>

namespace pneushield {
namespace {

// NaN and infinities become null (nlohmann would too; explicit keeps the intent readable).
nlohmann::json Number(double value) { return std::isfinite(value) ? nlohmann::json(value) : nlohmann::json(nullptr); }

nlohmann::json Matrix(const std::vector<double>& values, std::size_t n) {
  nlohmann::json rows = nlohmann::json::array();
  for (std::size_t a = 0; a < n; ++a) {
    nlohmann::json row = nlohmann::json::array();
    for (std::size_t b = 0; b < n; ++b) row.push_back(a * n + b < values.size() ? Number(values[a * n + b]) : nullptr);
    rows.push_back(row);
  }
  return rows;
}

}  // namespace

nlohmann::json MetricsToJson(const LoopMetrics& m) {
  return {{"k_storage_N_per_m", Number(m.k_storage)},
          {"k_loss_N_per_m", Number(m.k_loss)},
          {"loss_factor", Number(m.loss_factor)},
          {"c_eq_Ns_per_m", Number(m.c_eq)},
          {"energy_per_cycle_J", Number(m.energy_per_cycle)},
          {"k_extremes_N_per_m", Number(m.k_extremes)}};
}

nlohmann::json FitResultToJson(const FitResult& r) {
  const std::size_t np = r.parameters.size();
  nlohmann::json parameters = nlohmann::json::object();
  std::vector<std::string> names;
  std::vector<std::string> coordinates;
  for (const ParameterEstimate& p : r.parameters) {
    names.push_back(p.name);
    coordinates.push_back(p.log_scale ? "ln(" + p.name + ")" : p.name + "/scale");
    parameters[p.name] = {{"value", Number(p.value)},
                          {"std_error", p.has_std_error ? Number(p.std_error) : nullptr},
                          {"ci95_lower", p.has_std_error ? Number(p.ci95_lower) : nullptr},
                          {"ci95_upper", p.has_std_error ? Number(p.ci95_upper) : nullptr},
                          {"initial", Number(p.initial)},
                          {"lower", Number(p.lower)},
                          {"upper", Number(p.upper)},
                          {"at_bound", p.at_bound},
                          {"coordinate", p.log_scale ? "log" : "linear"}};
  }
  nlohmann::json conditions = nlohmann::json::array();
  for (const ConditionFit& c : r.conditions) {
    conditions.push_back({{"label", c.label},
                          {"frequency_Hz", Number(c.frequency_Hz)},
                          {"amplitude_m", Number(c.amplitude_m)},
                          {"simulated", c.simulated},
                          {"message", c.message},
                          {"r_squared", Number(c.r_squared)},
                          {"rms_residual_N", Number(c.rms_residual_N)},
                          {"cost", Number(c.cost)},
                          {"force_offset_N", Number(c.force_offset_N)},
                          {"min_pressure_ratio", Number(c.min_pressure_ratio)},
                          {"measured", MetricsToJson(c.measured_metrics)},
                          {"fitted", c.simulated ? MetricsToJson(c.fitted_metrics) : nlohmann::json(nullptr)}});
  }
  nlohmann::json starts = nlohmann::json::array();
  nlohmann::json final_costs = nlohmann::json::array();
  for (const StartSummary& s : r.starts) {
    nlohmann::json initial = nlohmann::json::object(), final_values = nlohmann::json::object();
    for (std::size_t k = 0; k < np && k < s.initial.size(); ++k) initial[names[k]] = Number(s.initial[k]);
    for (std::size_t k = 0; k < np && k < s.final_values.size(); ++k) final_values[names[k]] = Number(s.final_values[k]);
    starts.push_back({{"index", s.index},
                      {"initial", initial},
                      {"final", final_values},
                      {"usable", s.usable},
                      {"initial_cost", Number(s.initial_cost)},
                      {"final_cost", Number(s.final_cost)},
                      {"iterations", s.iterations},
                      {"termination", s.termination},
                      {"message", s.message},
                      {"simulation_failures", s.simulation_failures}});
    final_costs.push_back(Number(s.final_cost));
  }
  const IdentifiabilityReport& id = r.identifiability;
  nlohmann::json direction = nlohmann::json::array();
  for (const DirectionComponent& c : id.weakest_direction)
    direction.push_back({{"parameter", c.parameter}, {"coordinate", c.coordinate}, {"component", Number(c.component)}});
  nlohmann::json singular = nlohmann::json::array();
  for (double s : id.singular_values) singular.push_back(Number(s));
  return {{"jacobian", r.jacobian},
          {"parameters", parameters},
          {"correlation", {{"parameters", names}, {"matrix", Matrix(r.correlation, np)}}},
          {"covariance",
           {{"available", r.covariance_available},
            {"rank_deficient", r.covariance_rank_deficient},
            {"message", r.covariance_message},
            {"scaled_by_residual_variance", true},
            {"coordinates", coordinates},
            {"matrix", Matrix(r.covariance, np)}}},
          {"cost", Number(r.cost)},
          {"rms_residual_N", Number(r.rms_residual_N)},
          {"residual_variance", Number(r.residual_variance)},
          {"degrees_of_freedom", Number(r.degrees_of_freedom)},
          {"residual_count", r.residual_count},
          {"effective_points", Number(r.effective_points)},
          {"conditions", conditions},
          {"solver",
           {{"iterations", r.iterations}, {"termination", r.termination}, {"message", r.message}, {"converged", r.converged}}},
          {"simulations",
           {{"total", r.simulations}, {"failures", r.simulation_failures}, {"periods_integrated", r.periods_integrated}}},
          {"multistart",
           {{"count", r.starts.size()},
            {"best_start", r.best_start},
            {"final_costs", final_costs},
            {"cost_spread", Number(r.start_cost_spread)},
            {"starts", starts}}},
          {"identifiability",
           {{"singular_values", singular},
            {"coordinates", coordinates},
            {"condition_number", Number(id.condition_number)},
            {"weakest_direction", direction},
            {"weakest_direction_text", id.weakest_direction_text},
            {"weakest_direction_std_error", Number(id.weakest_direction_std_error)},
            {"rank", id.rank},
            {"rank_deficient", id.rank_deficient},
            {"identifiable", id.identifiable},
            {"involved", id.involved},
            {"warnings", id.warnings}}},
          {"fit_quality", r.poor_fit ? "poor" : "good"},
          {"warnings", r.warnings}};
}

}  // namespace pneushield
