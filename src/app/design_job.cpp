#include "pneushield/app/jobs.hpp"
#include "pneushield/core/error.hpp"

namespace pneushield {

int RunDesignJob(const ExperimentConfig&, const RunContext&) {
  throw InputError("kind = \"design\": this command is not available in this build yet");
}

}  // namespace pneushield
