#pragma once
// The vehicle job's view of the train analyses (eigen, critical speed, frequency-domain ride): thin
// adapters over the vehicle module that reduce them to the rows the job writes.
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "pneushield/vehicle/frequency_response.hpp"
#include "pneushield/vehicle/linear_model.hpp"
#include "pneushield/vehicle/statistical_linearization.hpp"
#include "pneushield/vehicle/ride_index.hpp"
#include "pneushield/vehicle/track.hpp"
#include "pneushield/vehicle/train.hpp"

namespace pneushield::vehicle_job {

struct Mode {
  double re = 0.0, im = 0.0;  // eigenvalue s (1/s)
  double f_Hz = 0.0, zeta = 0.0, lateral_share = 0.0;
  std::string dominant_dof;
};

struct EigenSummary {
  std::vector<Mode> modes;  // oscillatory modes (Im s > 0) and real ones, sorted by frequency
  Mode least;               // least-damped lateral mode (README "Eigenvalues")
  // Least-damped lateral mode in the car-body band (0.5-3 Hz, lateral share >= 0.5): the car-body hunting
  // candidate, which `least` (no upper frequency limit) usually is not. NaN f and zeta when there is none.
  Mode carbody;
};
constexpr double kCarbodyBandLow_Hz = 0.5, kCarbodyBandHigh_Hz = 3.0;

EigenSummary Eigen(const vehicle::LinearTrainModel& model);
// Lowest speed (m/s) where the least-damped lateral mode's damping ratio crosses 0; empty if stable up to
// max_speed_m_s.
std::optional<double> CriticalSpeed(const vehicle::TrainParams& params, double max_speed_m_s);

struct FrequencyDomainResult {
  std::map<std::string, double> sperling;  // per acceleration channel (lateral/vertical)
  std::map<std::string, double> rms;       // per acceleration channel
  std::map<std::string, vehicle::Spectrum> psd;  // floor, bogie and axlebox channels, one-sided
};

FrequencyDomainResult FrequencyDomain(const vehicle::TrainParams& params, const vehicle::LinearTrainModel& model,
                                      const vehicle::TrackSection& track, double f_min_Hz, double f_max_Hz,
                                      double df_Hz, std::optional<double> windshield_amplitude_m);
// The ride of a model as it is (its ports' describing functions included), by `method`.
FrequencyDomainResult FrequencyDomainOf(const vehicle::LinearTrainModel& analysed, const vehicle::TrackSection& track,
                                        double f_min_Hz, double f_max_Hz, double df_Hz, vehicle::ResponseMethod method);
// The track's one-sided temporal PSD at speed V (the components the track does not list are 0).
vehicle::InputPsd TrackInputPsd(const vehicle::TrackSection& track, double speed_m_s);
// Statistical linearisation at the model's speed over the analysis grid (analysis.frequency_domain).
vehicle::StatisticalResult Statistical(const vehicle::TrainParams& params, const vehicle::LinearTrainModel& model,
                                       const vehicle::TrackSection& track, double f_min_Hz, double f_max_Hz,
                                       double df_Hz);

}  // namespace pneushield::vehicle_job
