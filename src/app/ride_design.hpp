#pragma once
// The ride target's model in the loop (design.target.kind "ride", design/ride_target.hpp): the train of the
// top-level `vehicle` section with the candidate windshield as its inter-car element, its frequency-domain
// ride at analysis.speeds_km_h, and the checks of the joint (K' and pressures over design.band_Hz through
// the design's own DesignEvaluator, the stroke, the space). One evaluation per design is cached, and the
// subunit's describing function (its periodic steady states) is cached per subunit, so the counts that
// try the same subunit share it.
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

#include "pneushield/config/experiment.hpp"
#include "pneushield/design/design_config.hpp"
#include "pneushield/design/objective.hpp"
#include "pneushield/design/ride_target.hpp"
#include "pneushield/vehicle/describing_function.hpp"
#include "pneushield/vehicle/linear_model.hpp"
#include "pneushield/vehicle/train.hpp"
#include "vehicle_job_analyses.hpp"
#include "vehicle_job_config.hpp"

namespace pneushield::ride_design {

// Everything held fixed while designs are scored.
struct RideSetup {
  RideTarget target;
  vehicle::TrainParams train;  // the `vehicle` section; the candidate replaces intercar.element and .windshield
  vehicle::TrackSection track;
  vehicle_job::AnalysisSpec analysis;
  std::vector<std::string> car_labels;       // front to back
  std::vector<std::vector<int>> term_cars;   // per objective term: the cars it takes the worst of
  DesignProblem joint;                       // the K' and pressure checks (its target values are unused)
};

// InputError naming the key: a ride target without a vehicle section, a car that is no car of the train,
// subunit positions given for a varying count.
RideSetup MakeRideSetup(const ExperimentConfig& config, const DesignConfig& design);

// The frequency-domain ride of one train at one speed: the single call of the train's frequency domain in
// the ride design, so its linearisation of the windshield is the analysis spec's setting passed through
// (today: the describing function at analysis.frequency_domain.windshield_amplitude_m, or the small-signal
// law when that is null). `describing_function` (optional) is the subunit's, computed for that spec.
struct RideSpectra {
  vehicle_job::FrequencyDomainResult ride;
  double max_stroke_amplitude_m = 0.0;  // sqrt(2) sigma, the largest over the subunits
};
RideSpectra RideFrequencyDomain(const vehicle::TrainParams& train, const vehicle::LinearTrainModel& model,
                                const vehicle::TrackSection& track, const vehicle_job::FrequencyDomainSpec& spec,
                                const vehicle::DescribingFunction* describing_function = nullptr);
// The describing function RideFrequencyDomain uses for this spec, or nullopt (small-signal law).
std::optional<vehicle::DescribingFunction> SpecDescribingFunction(const WindshieldParams& windshield,
                                                                  const vehicle_job::FrequencyDomainSpec& spec);

struct RideEvaluation {
  DesignEvaluation design;  // objective J, failure, constraints (joint's and the ride target's, one violation)
  std::vector<std::vector<double>> term_values;  // [term][speed]
  std::vector<double> term_reduced;              // Q_t
  double max_stroke_amplitude_m = 0.0;
  double min_k_storage_N_per_m = 0.0, max_k_storage_N_per_m = 0.0;
  double total_aux_volume_m3 = 0.0;
  std::vector<RideSpectra> per_speed;  // the frequency domain at analysis.speeds_km_h (no spectra kept)
  double stroke_margin_m = 0.0, k_storage_low_margin_N_per_m = 0.0, k_storage_high_margin_N_per_m = 0.0,
         aux_volume_margin_m3 = 0.0;
};

class RideEvaluator {
 public:
  // grid: the frequency domain's (the search grid, or the analysis grid for the final evaluation).
  RideEvaluator(RideSetup setup, vehicle_job::FrequencyDomainSpec grid);
  const RideSetup& setup() const { return setup_; }
  const vehicle_job::FrequencyDomainSpec& grid() const { return grid_; }
  // Thread-safe, deterministic; never throws for a bad design or a failed simulation (marked failed).
  RideEvaluation Evaluate(const WindshieldParams& windshield) const;
  // Evaluations computed (cache misses) so far.
  long computed() const;

 private:
  RideEvaluation Compute(const WindshieldParams& windshield) const;
  RideSetup setup_;
  vehicle_job::FrequencyDomainSpec grid_;
  DesignEvaluator joint_;
  mutable std::mutex mutex_;
  mutable std::map<std::string, RideEvaluation> evaluations_;
  mutable std::map<std::string, std::shared_ptr<const vehicle::DescribingFunction>> functions_;
  mutable long computed_ = 0;
};

// The train with `windshield` as its inter-car element.
vehicle::TrainParams WithWindshield(const vehicle::TrainParams& train, const WindshieldParams& windshield);

}  // namespace pneushield::ride_design
