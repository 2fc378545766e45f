#include "pneushield/app/jobs.hpp"
#include "pneushield/core/error.hpp"

namespace pneushield {

int RunLoopsJob(const ExperimentConfig&, const RunContext&) {
  throw InputError("kind = \"loops\": this command is not available in this build yet");
}

}  // namespace pneushield
