#pragma once
// `pneushield ride --out DIR FILE... [--set data.columns=[...]] [--set output.plots=false]`: ride comfort of line-test acceleration
// records (README "Ride indices of measured car-body accelerations"). Per file and channel: Sperling W and RMS per non-overlapping 5-s window
// (ride.csv), their maximum and mean and the EN 12299 weighted 95th-percentile RMS (ride_summary.csv),
// N_MV for records with a channel in each direction (comfort.csv), Welch spectra (spectra.csv), plots, summary.json,
// config.resolved.json and provenance.json. Bad input: InputError naming file:line or the key, nothing
// written.
#include <filesystem>
#include <nlohmann/json.hpp>
#include <vector>

#include "pneushield/app/run_context.hpp"

namespace pneushield {

// output_section: {"plots": true | false} (default: plots on).
int RunRideCommand(const std::vector<std::filesystem::path>& files, const nlohmann::json& data_section,
                   const RunContext& context, const nlohmann::json& output_section = nlohmann::json::object());

}  // namespace pneushield
