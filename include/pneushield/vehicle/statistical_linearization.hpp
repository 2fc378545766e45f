#pragma once
// Statistical (equivalent) linearisation of the train's nonlinear elements for the frequency domain and
// the eigenvalues (docs/guide/vehicle.md "Statistical linearisation"), iterated to consistency with the
// response it produces:
//  - each windshield subunit by its describing function at the stroke amplitude X = sqrt(2) sigma_stroke
//    (the amplitude of a sinusoid with the response's RMS stroke);
//  - each bilinear Maxwell damper (yaw dampers, inter-car dampers) by its equivalent damping at the RMS
//    velocity across its dashpot, c_eq = E[F v]/E[v^2] = c2 + (c1 - c2) erf(v0/(sqrt(2) sigma_v));
//  - with a tabulated wheel-rail geometry (profiles, delta-r table), each wheelset's equivalent conicity
//    (EN 15302) at the amplitude sqrt(2) sigma_y of its lateral displacement relative to the track.
// Every sigma comes from the response PSD integrated over the analysis grid (trapezoid rule).
#include <complex>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "pneushield/vehicle/describing_function.hpp"
#include "pneushield/vehicle/frequency_response.hpp"
#include "pneushield/vehicle/linear_model.hpp"
#include "pneushield/vehicle/train.hpp"

namespace pneushield::vehicle {

// E[F(v) v]/E[v^2] for a zero-mean Gaussian velocity of standard deviation sigma and the bilinear law
// F = c1 v (|v| <= v0), sign(v) (c1 v0 + c2 (|v| - v0)) beyond: by Stein's lemma E[F'(v)], the slope c1
// weighted by P(|v| <= v0). sigma = 0 gives c1.
double BilinearEquivalentDamping(double c1_Ns_per_m, double c2_Ns_per_m, double v0_m_per_s, double sigma_m_per_s);

// Describing functions of one subunit on a log-spaced amplitude grid X_k = reference * 10^(k / per_decade),
// each computed once on first use (a periodic steady state per frequency point), and K*(f, X) linear in
// log X between the two grid amplitudes around X (Re and Im separately). An amplitude on the grid (the
// reference itself, for one) gives that grid point's describing function exactly. Not thread-safe: one
// cache per thread of work.
class DescribingFunctionCache {
 public:
  // options.amplitude_m is ignored; the frequency grid and solver settings are those of every node.
  DescribingFunctionCache(const SubunitParams& subunit, const Ambient& ambient, const DescribingFunctionOptions& options,
                          int nodes_per_decade = 8, double reference_amplitude_m = 1e-3);
  // Amplitudes are clamped to [kMinAmplitude_m, kMaxAmplitude_m] (below: the small-signal law within the
  // grid's interpolation; above: beyond any bellow's travel).
  static constexpr double kMinAmplitude_m = 1e-6, kMaxAmplitude_m = 0.02;
  // K*(f) at amplitude X. InputError/NumericalError when a node's periodic steady state fails.
  DescribingFunctionBlend At(double amplitude_m);
  int NodesComputed() const { return static_cast<int>(nodes_.size()); }

 private:
  std::shared_ptr<const DescribingFunction> Node(int k);
  SubunitParams subunit_;
  Ambient ambient_;
  DescribingFunctionOptions options_;
  int per_decade_;
  double reference_m_;
  std::map<int, std::shared_ptr<const DescribingFunction>> nodes_;
};

// A Zener law K_lo + dK s tau/(1 + s tau) fitted (least squares relative to |K*|) to a describing
// function over [f_low, f_high]: the eigenvalues' rational stand-in for the subunit at its amplitude.
PortLinearization ZenerFit(const std::function<std::complex<double>(double)>& stiffness, double f_low_Hz,
                           double f_high_Hz);

struct StatisticalOptions {
  double f_min_Hz = 0.1, f_max_Hz = 40.0, df_Hz = 0.0025;
  double tolerance = 1e-3;  // kSigmaTolerance: the largest relative change of any sigma at convergence
  int max_iterations = 40;
  // The solver of every iteration's response: modal with the subunits' describing functions as a
  // low-rank correction, or kDirect (one dense solve per frequency, the windshield_amplitude_m path's).
  ResponseMethod method = ResponseMethod::kModalLowRank;
  // Forces every subunit's amplitude (no iteration of the windshield; the check against
  // analysis.frequency_domain.windshield_amplitude_m).
  std::optional<double> fixed_windshield_amplitude_m;
  int describing_nodes_per_decade = 8;
  double eigen_fit_low_Hz = 0.5, eigen_fit_high_Hz = 3.0;  // the car-body band of the eigen Zener fit
};
constexpr double kSigmaTolerance = 1e-3;

struct LinearizedSubunit {
  std::string port;
  double stroke_sigma_m = 0.0, amplitude_m = 0.0;  // amplitude = sqrt(2) sigma
};
struct LinearizedDamper {
  std::string port;
  double velocity_sigma_m_per_s = 0.0;  // across the dashpot
  double equivalent_damping_Ns_per_m = 0.0;
};
struct LinearizedWheelset {
  std::string body;
  double lateral_sigma_m = 0.0;  // of y - y_track
  double conicity = 0.0;         // at amplitude sqrt(2) sigma (tabulated geometry) or the configured one
};

struct StatisticalResult {
  bool converged = false;
  int iterations = 0;
  double max_relative_change = 0.0;  // of the last iteration
  std::string message;               // why it did not converge
  std::vector<LinearizedSubunit> subunits;
  std::vector<LinearizedDamper> dampers;
  std::vector<LinearizedWheelset> wheelsets;
  // The model at the final linearisation: subunits by their describing functions (frequency domain), and
  // the same with each subunit's Zener fit in place of its linearisation (eigenvalues, no describing
  // functions).
  LinearTrainModel frequency_model, eigen_model;
};

// Iterates from the small-signal linearisation. params: the train the model was built from (its
// windshield, dampers and contact); model: BuildTrain(params, V). Non-convergence is a status, not an
// exception.
StatisticalResult StatisticalLinearization(const TrainParams& params, const LinearTrainModel& model,
                                           const InputPsd& input_psd, const StatisticalOptions& options,
                                           DescribingFunctionCache* cache = nullptr);

// One step of the iteration: re-linearises at `at`'s sigmas (subunits, dampers, wheelsets), computes the
// response and returns its sigmas and models (iterations = 1, converged when no sigma moved by more than
// the tolerance). The fixed-point check.
StatisticalResult StatisticalStep(const TrainParams& params, const LinearTrainModel& model, const InputPsd& input_psd,
                                  const StatisticalOptions& options, const StatisticalResult& at,
                                  DescribingFunctionCache* cache = nullptr);

}  // namespace pneushield::vehicle
