#include "pneushield/app/jobs.hpp"
#include "pneushield/core/error.hpp"

namespace pneushield {

int RunExperiment(const ExperimentConfig& config, const RunContext& context) {
  if (config.kind == "simulate") return RunSimulateJob(config, context);
  if (config.kind == "characterize") return RunCharacterizeJob(config, context);
  if (config.kind == "loops") return RunLoopsJob(config, context);
  if (config.kind == "fit") return RunFitJob(config, context);
  if (config.kind == "design") return RunDesignJob(config, context);
  if (config.kind == "explore") return RunExploreJob(config, context);
  throw InputError("kind = \"" + config.kind + "\": unknown kind");
}

}  // namespace pneushield
