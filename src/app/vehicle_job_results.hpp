#pragma once
// What one case of the vehicle job (a variant at a speed) computed, typed, for the tables, the summary
// and the plots to read.
#include <algorithm>
#include <cstddef>
#include <functional>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "vehicle_job_analyses.hpp"
#include "vehicle_job_channels.hpp"
#include "vehicle_job_time_domain.hpp"

namespace pneushield::vehicle_job {

// Primary (axlebox -> bogie frame) and secondary (bogie frame -> floor above it) amplitude ratios of one
// bogie and direction, from one method's spectra, on the frame spectrum's grid (f > 0, at most ~2000 lines).
struct TransmissibilityCurve {
  int car = 0;
  int bogie = 1;
  std::string direction;  // "lateral", "vertical"
  std::string method;     // "frequency_domain", "time_domain"
  std::vector<double> f_Hz, primary, secondary;  // NaN where the denominator's PSD is 0
};

struct CaseResult {
  int variant = 0;
  double speed_km_h = 0.0;
  EigenSummary eigen;
  FrequencyDomainResult fd;
  TimeDomainRide td;
  std::vector<TransmissibilityCurve> transmissibility;
  // Statistical linearisation (either analysis asked for it): its amplitudes and status; the models are
  // dropped once the analyses have used them.
  std::optional<vehicle::StatisticalResult> linearization;
};

// The ratios of every bogie and direction, frequency domain then time domain, where both spectra exist.
std::vector<TransmissibilityCurve> TransmissibilityOf(const CaseResult& c, const TrainChannels& channels);

// The step through a frequency-domain spectrum's lines that psd.csv and the transmissibility keep: the
// analysis grid is fine (0.0025 Hz), the tables take at most ~2000 lines per channel.
inline std::size_t PsdTableStride(std::size_t lines) { return std::max<std::size_t>(1, lines / 2000); }

// m[key], NaN when absent.
double Lookup(const std::map<std::string, double>& m, const std::string& key);

// Variant v's case at its highest speed among those where `has` holds (every case when empty); the first
// of equal speeds; nullptr when there is none.
const CaseResult* HighestSpeedCase(const std::vector<CaseResult>& cases, int variant,
                                   const std::function<bool(const CaseResult&)>& has = {});

}  // namespace pneushield::vehicle_job
