// The run and validate functions of each job kind (the kinds themselves: config/experiment_kinds.hpp).
#include "pneushield/app/job_kinds.hpp"

#include <iterator>

#include "pneushield/app/jobs.hpp"
#include "pneushield/core/error.hpp"

namespace pneushield {
namespace {

struct JobFunctions {
  const char* kind;
  int (*run)(const ExperimentConfig&, const RunContext&);
  void (*validate)(const ExperimentConfig&);
};
constexpr JobFunctions kJobFunctions[] = {
    {"simulate", &RunSimulateJob, &ValidateSimulateJob}, {"characterize", &RunCharacterizeJob, &ValidateCharacterizeJob},
    {"loops", &RunLoopsJob, &ValidateLoopsJob},          {"fit", &RunFitJob, &ValidateFitJob},
    {"design", &RunDesignJob, &ValidateDesignJob},       {"explore", &RunExploreJob, &ValidateExploreJob},
    {"vehicle", &RunVehicleJob, &ValidateVehicleJob},    {"contact", &RunContactJob, &ValidateContactJob},
    {"uncertainty", &RunUncertaintyJob, &ValidateUncertaintyJob}};

std::vector<JobKind> MakeJobKinds() {
  std::vector<JobKind> kinds;
  for (const ExperimentKind& declared : ExperimentKindList()) {
    JobKind k;
    static_cast<ExperimentKind&>(k) = declared;
    for (const JobFunctions& f : kJobFunctions)
      if (declared.name == f.kind) {
        k.run = f.run;
        k.validate = f.validate;
      }
    PNEUSHIELD_CHECK(k.run && k.validate) << "kind \"" << declared.name
                                          << "\" (config/experiment_kinds.cpp) has no functions in src/app/job_kinds.cpp";
    kinds.push_back(k);
  }
  PNEUSHIELD_CHECK(kinds.size() == std::size(kJobFunctions))
      << "src/app/job_kinds.cpp attaches functions to a kind that config/experiment_kinds.cpp does not declare";
  return kinds;
}

}  // namespace

const std::vector<JobKind>& JobKinds() {
  static const std::vector<JobKind> kinds = MakeJobKinds();
  return kinds;
}

const JobKind& FindJobKind(const std::string& name) {
  for (const auto& k : JobKinds())
    if (k.name == name) return k;
  throw InputError("kind = \"" + name + "\": unknown kind (valid: " + Join(ExperimentKinds()) + ")");
}

int RunExperiment(const ExperimentConfig& config, const RunContext& context) {
  return FindJobKind(config.kind).run(config, context);
}

void ValidateExperiment(const ExperimentConfig& config) { FindJobKind(config.kind).validate(config); }

}  // namespace pneushield
