#pragma once
// The design job's ride target (design.target.kind "ride"): run and validate (src/app/ride_design_job.cpp).
#include "pneushield/app/run_context.hpp"
#include "pneushield/config/experiment.hpp"
#include "pneushield/design/design_config.hpp"

namespace pneushield {

int RunRideDesignJob(const ExperimentConfig& config, const DesignConfig& design, const RunContext& context);
// InputError naming the key (the train, the cars of the objective's terms).
void ValidateRideDesign(const ExperimentConfig& config, const DesignConfig& design);

}  // namespace pneushield
