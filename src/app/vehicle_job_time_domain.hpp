#pragma once
// The vehicle job's time domain: one run of the train over its synthesised track, reduced to the ride
// values per channel (windowed Sperling, 5-s RMS, Welch spectra) and, where asked, the time histories.
#include <cmath>
#include <functional>
#include <map>
#include <string>
#include <vector>

#include "pneushield/vehicle/linear_model.hpp"
#include "pneushield/vehicle/ride_index.hpp"
#include "pneushield/vehicle/time_domain.hpp"
#include "pneushield/vehicle/track.hpp"
#include "vehicle_job_config.hpp"
#include "vehicle_job_stability.hpp"

namespace pneushield::vehicle_job {

// Sampled histories: the motor cars' floor outputs, then each subunit's stroke, force and pressures.
struct TimeHistory {
  struct Column {
    std::string header;          // "M2.floor_centre.ay [m/s^2]", "J12.subunit1.stroke [m]"
    vehicle::OutputRole role;    // the output's role; a subunit's columns: the default role
    std::vector<double> values;  // one per time
  };
  std::vector<double> time_s;
  std::vector<Column> columns;
};

// The lateral oscillation of one car in a run with nonlinear wheel-rail contacts: the car-body-hunting
// measures beside the ride indices. f0 is the largest line of the car body's floor-centre lateral
// acceleration in the car-body-hunting band (1-3 Hz); the oscillation is that acceleration band-passed to
// f0 +- 0.5 Hz, its amplitude sqrt(2) times the largest 5-s RMS (a sinusoid's amplitude, the bounded
// limit cycle's size when it hunts), and the displacement amplitude a / (2 pi f0)^2. The car's wheelsets,
// lateral against the track, in the same band, and their largest excursion |y - y_t| over the record.
struct CarOscillation {
  int car = -1;
  double f_Hz = NAN;
  double acc_amplitude_m_s2 = NAN;
  double displacement_amplitude_m = NAN;
  double wheelset_amplitude_m = NAN;    // the largest of the car's wheelsets
  double wheelset_max_m = NAN;          // max |y - y_t| over the car's wheelsets and the record
  double sigma_y_rms_max_N = NAN;       // the largest EN 14363 Sigma Y (sliding 100 m RMS) of the car's wheelsets
  double sigma_y_limit_N = NAN;
};
inline constexpr double kCarbodyHuntingBandLo_Hz = 1.0;
inline constexpr double kCarbodyHuntingBandHi_Hz = 3.0;
inline constexpr double kOscillationHalfBand_Hz = 0.5;

struct TimeDomainRide {
  bool ok = true;
  std::string message;
  double wall_s = 0.0;
  long steps = 0;
  // Per ride channel name: windowed Sperling (max, mean over the 5-s windows) and the 5-s RMS max.
  std::map<std::string, double> sperling_max, sperling_mean, rms_max;
  std::map<std::string, vehicle::Spectrum> spectra;
  TimeHistory history;  // when asked
  double max_stroke_m = 0.0;
  // With nonlinear wheel-rail contacts: EN 14363 per wheelset, and the leading wheelset's Sigma Y
  // against distance (for the plot).
  std::vector<En14363Row> en14363;
  std::string guiding_wheelset;
  std::vector<double> guiding_distance_m, guiding_force_N;
  std::vector<CarOscillation> oscillation;  // with nonlinear wheel-rail contacts: one per car, front to back
};

// The cars' oscillation measures of a run with nonlinear wheel-rail contacts (empty without them).
std::vector<CarOscillation> CarOscillations(const vehicle::LinearTrainModel& model, const vehicle::TimeDomainResult& run,
                                            const std::vector<En14363Row>& en14363, double sample_rate_Hz);

// on_simulated: called with the simulated seconds gained since its last call (warm-up included), about
// once per simulated second and once at the end so that the calls add up to warmup_s + duration_s
// (also when the run stops early). May be empty.
TimeDomainRide RunTimeDomain(const TimeDomainSpec& td, const FrequencyDomainSpec& fd, const vehicle::TrackSection& track,
                             const vehicle::TrainParams& train, const vehicle::LinearTrainModel& model,
                             const std::function<void(double seconds)>& on_simulated = {});

}  // namespace pneushield::vehicle_job
