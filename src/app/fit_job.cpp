#include "pneushield/app/jobs.hpp"
#include "pneushield/core/error.hpp"

namespace pneushield {

int RunFitJob(const ExperimentConfig&, const RunContext&) {
  throw InputError("kind = \"fit\": this command is not available in this build yet");
}

}  // namespace pneushield
