#include "pneushield/app/jobs.hpp"
#include "pneushield/core/error.hpp"

namespace pneushield {

int RunExploreJob(const ExperimentConfig&, const RunContext&) {
  throw InputError("kind = \"explore\": this command is not available in this build yet");
}

}  // namespace pneushield

namespace pneushield {
int RunMergeCommand(const std::vector<std::filesystem::path>&, const RunContext&) {
  throw InputError("merge: this command is not available in this build yet");
}
int RunReproduceCommand(const std::filesystem::path&, const RunContext&) {
  throw InputError("reproduce: this command is not available in this build yet");
}
}  // namespace pneushield
