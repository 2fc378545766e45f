#pragma once
// The vehicle job's plots, from the typed case results (the numbers the tables hold): Sperling over speed,
// car-body RMS, the motor car's floor spectra and time histories, transmissibility, the root locus, least
// damping and the stability map.
#include <utility>
#include <vector>

#include "pneushield/app/run_context.hpp"
#include "vehicle_job_config.hpp"
#include "vehicle_job_results.hpp"

namespace pneushield::vehicle_job {

// The band the track excites at this speed, as the time domain synthesises it: the analysis band
// (frequency_domain.f_min_Hz..f_max_Hz), within V/200..V/2 for TB/T 3352 (published for 2-200 m).
std::pair<double, double> TrackBand_Hz(const VariantSetup& variant, double speed_km_h);

// Files: plots/sperling_lateral.svg and sperling_vertical.svg (a panel per car), rms_per_car_dof.svg
// (translational and rotational panels), motor_car_spectrum_{ax,ay,az}.svg (a panel per variant),
// motor_car_time_history.svg (ax and ay per variant), transmissibility.svg (2 x 2), root_locus.svg,
// least_damping_vs_speed.svg, and stability_map*.svg where variants differ only in the conicity.
void PlotVehicleResults(const std::vector<VariantSetup>& variants, const std::vector<CaseResult>& cases,
                        const TrainChannels& channels, PlotCollector* plots);

}  // namespace pneushield::vehicle_job
