#include "pneushield/core/error.hpp"
#include "pneushield/vehicle/describing_function.hpp"
#include "pneushield/vehicle/frequency_response.hpp"

#include <memory>

#include "vehicle_job_analyses.hpp"
#include "vehicle_job_channels.hpp"

#include <cmath>
#include <complex>

#include "pneushield/vehicle/eigen_analysis.hpp"

namespace pneushield::vehicle_job {
namespace {


Mode FromModel(const vehicle::Mode& m) {
  Mode out;
  out.re = m.eigenvalue.real();
  out.im = m.eigenvalue.imag();
  out.f_Hz = m.frequency_Hz;
  out.zeta = m.damping_ratio;
  out.lateral_share = m.lateral_share;
  out.dominant_dof = m.dominant_dof_name;
  return out;
}

}  // namespace

EigenSummary Eigen(const vehicle::LinearTrainModel& model) {
  EigenSummary out;
  const vehicle::ModalAnalysis analysis = vehicle::ComputeModes(model, true);
  if (!analysis.ok()) throw NumericalError("eigen analysis at " + FormatNumber(model.speed_m_s) + " m/s: " + analysis.message);
  for (const auto& m : analysis.modes) out.modes.push_back(FromModel(m));
  const vehicle::LeastDamped least = vehicle::LeastDampedLateralMode(analysis);
  if (least.found) {
    out.least = FromModel(least.mode);
    out.least.zeta = least.zeta;
  } else {
    out.least.zeta = NAN;
    out.least.f_Hz = NAN;
  }
  out.carbody.zeta = NAN;
  out.carbody.f_Hz = NAN;
  for (const Mode& m : out.modes)
    if (m.f_Hz >= kCarbodyBandLow_Hz && m.f_Hz <= kCarbodyBandHigh_Hz && m.lateral_share >= 0.5 &&
        !(m.zeta >= out.carbody.zeta))
      out.carbody = m;
  return out;
}

std::optional<double> CriticalSpeed(const vehicle::TrainParams& params, double max_speed_m_s) {
  vehicle::CriticalSpeedOptions options;
  options.max_m_s = max_speed_m_s;
  const auto r = vehicle::FindCriticalSpeed([&](double v) { return vehicle::BuildTrain(params, v); }, options);
  if (r.status != vehicle::EigenStatus::kOk) throw NumericalError("critical speed: " + r.message);
  if (!r.found) return std::nullopt;
  return r.speed_m_s;
}

vehicle::InputPsd TrackInputPsd(const vehicle::TrackSection& track, double speed_m_s) {
  const auto spectrum = std::make_shared<const vehicle::TrackSpectrum>(vehicle::MakeSpectrum(track));
  std::vector<bool> used(3, false);
  for (auto c : track.components) used[static_cast<std::size_t>(c)] = true;
  return [spectrum, used, speed_m_s](vehicle::TrackComponent c, double f) {
    return used[static_cast<std::size_t>(c)] ? spectrum->Temporal(c, f, speed_m_s) : 0.0;
  };
}

// Frequency-domain ride through the vehicle module (modal, or direct where a describing function
// replaces the windshield's small-signal law): G_y = sum_k |H_k|^2 G_k with each component's inputs
// delayed behind the leading wheelset.
FrequencyDomainResult FrequencyDomain(const vehicle::TrainParams& params, const vehicle::LinearTrainModel& model,
                                      const vehicle::TrackSection& track, double f_min_Hz, double f_max_Hz,
                                      double df_Hz, std::optional<double> windshield_amplitude_m) {
  vehicle::LinearTrainModel analysed = model;
  if (windshield_amplitude_m) {
    vehicle::DescribingFunctionOptions options;
    options.amplitude_m = *windshield_amplitude_m;
    options.f_min_Hz = f_min_Hz;
    options.f_max_Hz = f_max_Hz;
    const auto function =
        vehicle::SubunitDescribingFunction(params.intercar.windshield.subunit, params.intercar.windshield.ambient, options);
    if (!function.ok())
      throw NumericalError("analysis.frequency_domain.windshield_amplitude_m = " +
                           FormatNumber(*windshield_amplitude_m) + ": describing function: " + function.message);
    vehicle::ApplyDescribingFunction(function, &analysed);
  }
  return FrequencyDomainOf(analysed, track, f_min_Hz, f_max_Hz, df_Hz, vehicle::ResponseMethod::kAuto);
}

FrequencyDomainResult FrequencyDomainOf(const vehicle::LinearTrainModel& analysed, const vehicle::TrackSection& track,
                                        double f_min_Hz, double f_max_Hz, double df_Hz, vehicle::ResponseMethod method) {
  const vehicle::InputPsd input_psd = TrackInputPsd(track, analysed.speed_m_s);
  std::vector<std::string> channels;
  std::vector<vehicle::RideDirection> directions;
  for (const auto& output : analysed.outputs)
    if (IsRideChannel(output) && output.acceleration_map.size() > 0) {
      channels.push_back(output.name);
      directions.push_back(DirectionOf(output.role));
    }
  const std::vector<double> grid = vehicle::FrequencyGrid(f_min_Hz, f_max_Hz, df_Hz);
  const auto spectra = vehicle::ComputeResponseSpectra(analysed, channels, grid, input_psd, method);
  FrequencyDomainResult out;
  for (std::size_t c = 0; c < channels.size(); ++c) {
    const std::string& name = channels[c];
    const int column = spectra.OutputIndex(name);
    std::vector<double> psd(grid.size());
    for (std::size_t i = 0; i < grid.size(); ++i) psd[i] = spectra.psd(static_cast<int>(i), column);
    out.rms[name] = spectra.rms[static_cast<std::size_t>(column)];
    const auto dir = directions[c];
    if (dir != vehicle::RideDirection::kLongitudinal) out.sperling[name] = vehicle::SperlingFromPsd(grid, psd, dir);
    out.psd[name] = vehicle::Spectrum{grid, std::move(psd)};
  }
  return out;
}

vehicle::StatisticalResult Statistical(const vehicle::TrainParams& params, const vehicle::LinearTrainModel& model,
                                       const vehicle::TrackSection& track, double f_min_Hz, double f_max_Hz,
                                       double df_Hz) {
  vehicle::StatisticalOptions options;
  options.f_min_Hz = f_min_Hz;
  options.f_max_Hz = f_max_Hz;
  options.df_Hz = df_Hz;
  return vehicle::StatisticalLinearization(params, model, TrackInputPsd(track, model.speed_m_s), options);
}

}  // namespace pneushield::vehicle_job
