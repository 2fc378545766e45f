#pragma once
// The identification problem without the optimiser: which parameters are free (and in which
// coordinates they are fitted), the measured test conditions, and the weighted residuals of one
// condition with their Jacobian (CVODES sensitivities of the periodic steady state, or central
// differences). The Ceres solve is in fit/fitter.hpp.
//
// Residuals of a condition with M phase points theta_j = phase_of_first_sample + 2*pi*j/M:
//     r_j = (F_model(theta_j) - F_measured(theta_j)) / sigma_j
// with F_model the periodic steady-state force of the whole device under x = X sin(theta) (or, with
// measured excitation, under the averaged measured stroke itself) at the condition's measured
// frequency. Fitted coordinates u: ln(value) for positive parameters, value/scale for the others
// (scale = max(|lower|, |upper|)), so every Jacobian column is a response to a comparable change.
#include <cstdint>
#include <string>
#include <vector>

#include "pneushield/config/experiment.hpp"
#include "pneushield/metrics/loop_metrics.hpp"
#include "pneushield/preprocess/loop_preprocess.hpp"
#include "pneushield/sim/periodic_steady_state.hpp"

namespace pneushield {

enum class FitJacobian { kSensitivity, kCentral };
FitJacobian FitJacobianFromString(const std::string& name);  // "sensitivity", "central"
std::string ToString(FitJacobian jacobian);

enum class FitWeights { kNoise, kUniform };
FitWeights FitWeightsFromString(const std::string& name);  // "noise", "uniform"
std::string ToString(FitWeights weights);

enum class FitExcitation { kSinusoid, kMeasured };
FitExcitation FitExcitationFromString(const std::string& name);  // "sinusoid", "measured"
std::string ToString(FitExcitation excitation);

// A free parameter, named by its config key (windshield.subunit or damper keys).
struct FreeParameter {
  std::string name;
  double initial = 0.0, lower = 0.0, upper = 0.0;
  bool log_scale = true;  // IsPositiveParameter(name): fitted as ln(value)

  double scale() const;                       // linear coordinates: max(|lower|, |upper|)
  double ToFitted(double value) const;        // u(value)
  double FromFitted(double u) const;          // value(u)
  double ValuePerFitted(double value) const;  // d value / d u at value
};

// Model family and base parameters the free parameters are set into. The windshield is excited
// longitudinally (a damper rig's stroke); its force is subunit_count times one subunit's force.
struct FitModel {
  ModelFamily family = ModelFamily::kWindshield;
  WindshieldParams windshield;
  MaxwellDamperParams damper;
};

// Checks every free parameter: known name for the family (not subunit_count), numeric bounds
// lower < upper with the initial value inside, log-scaled parameters with lower > 0, and the model
// valid at both bounds. Throws InputError "<path>.<name>.<field> = <value>: <rule>".
void ValidateFreeParameters(const FitModel& model, const std::vector<FreeParameter>& free,
                            const std::string& path = "fit.free");

// The base model with the free parameters set to `values` (natural units, one per free parameter).
FitModel WithValues(const FitModel& model, const std::vector<FreeParameter>& free, const std::vector<double>& values);

// One test condition: the averaged measured loop at uniform phase points.
struct FitCondition {
  std::string label;  // source file or a name
  double frequency_Hz = 0.0;
  double amplitude_m = 0.0;
  double phase_of_first_sample_rad = 0.0;
  std::vector<double> displacement_m;  // averaged measured stroke at the phase points
  std::vector<double> force_N;         // averaged measured force at the phase points
  std::vector<double> sigma_N;         // standard deviation of each averaged force point
  // Number of statistically independent points among force_N (fewer than its size when the record
  // had fewer samples per cycle than phase points, so neighbouring points share noise); 0 = all.
  double independent_points = 0.0;
  bool sigma_is_noise = true;    // sigma_N estimates the noise (false: uniform weights, 1 N)
  LoopMetrics measured_metrics;  // ComputeLoopMetrics of the measured loop

  std::size_t size() const { return force_N.size(); }
  // Independent points (independent_points, or all), before nuisance parameters such as the offset.
  double effective_points() const;
};

// From a preprocessed measurement. kNoise: sigma = the loop's pooled per-point noise
// (rms of force_noise_per_bin_N) inflated by sqrt(M / samples per cycle) when the record had fewer
// samples per cycle than M phase points (independent_points is set to match); kUniform: sigma = 1 N.
// Throws InputError when the noise is zero or not finite with kNoise (noise-free data need kUniform).
FitCondition MakeFitCondition(const PreprocessedLoop& loop, FitWeights weights);

struct ResidualOptions {
  FitJacobian jacobian = FitJacobian::kSensitivity;
  FitExcitation excitation = FitExcitation::kSinusoid;
  // A constant force offset per condition (load-cell zero; what is left of a linear drift after
  // preprocessing removes its slope) is eliminated from the residuals by variable projection:
  // r = (F_model - F_measured - c)/sigma with the weighted-mean c, costing one degree of freedom
  // per condition. Off: the loops are compared as they are.
  bool fit_force_offset = true;
  SolverOptions solver;           // samples_per_period is replaced by a multiple of the phase points
  double central_step = 1e-4;     // central-difference step in fitted coordinates
  // Budgets of one simulation inside a fit: an optimiser probing a failing region (a bellow squeezed
  // empty, a near-vacuum charge) must fail fast, not crawl. A period normally takes a few hundred
  // integrator steps.
  long max_steps_per_period = 20000;
  int max_fallback_periods = 100;  // cycling after a failed shooting Newton
  bool IsValid(std::string* why) const;
};

// Weighted residuals of one condition at given parameter values (natural units) and, when asked,
// their Jacobian with respect to the fitted coordinates (row-major M x free.size()).
struct ResidualEvaluation {
  bool ok = false;
  std::string message;                 // why the simulation failed
  std::vector<double> residuals;       // weighted, M
  std::vector<double> model_force_N;   // F_model at the phase points (plus the offset), M
  double force_offset_N = 0.0;         // fitted offset, measured minus model (fit_force_offset)
  std::vector<double> jacobian;        // d residual / d u, M x P row-major (when requested)
  int simulations = 0;                 // periodic steady states solved
  int periods_integrated = 0;
  double min_pressure_ratio = 1.0;
  LoopMetrics model_metrics;           // metrics of the model loop (sinusoidal excitation)
};

// Stateful evaluator of one condition: keeps the last converged orbit as a warm start for the next
// call, so a sequence of nearby evaluations (an optimiser's) needs few periods each. Not
// thread-safe; one per condition and thread.
class ConditionEvaluator {
 public:
  ConditionEvaluator(const FitModel& model, std::vector<FreeParameter> free, FitCondition condition,
                     const ResidualOptions& options);
  ~ConditionEvaluator();
  ConditionEvaluator(ConditionEvaluator&&) noexcept;
  ConditionEvaluator& operator=(ConditionEvaluator&&) noexcept;

  // values: natural units. Numerical failure is reported in the result, never thrown.
  ResidualEvaluation Evaluate(const std::vector<double>& values, bool with_jacobian);
  const FitCondition& condition() const;
  // Names of free parameters whose Jacobian columns come from central differences even in
  // sensitivity mode (the model has no analytic derivative for them, e.g. laminar_pressure_ratio).
  std::vector<std::string> CentralDifferenceParameters() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// One-shot convenience wrapper (no warm start).
ResidualEvaluation EvaluateConditionResiduals(const FitModel& model, const std::vector<FreeParameter>& free,
                                              const FitCondition& condition, const std::vector<double>& values,
                                              const ResidualOptions& options, bool with_jacobian);

}  // namespace pneushield
