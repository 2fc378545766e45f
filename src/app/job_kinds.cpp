// The run and validate functions of each job kind (the kinds themselves: config/experiment_kinds.hpp).
#include "pneushield/app/job_kinds.hpp"

#include <filesystem>
#include <iterator>

#include "pneushield/app/job_reports.hpp"
#include "pneushield/app/config_keys.hpp"
#include "pneushield/app/jobs.hpp"
#include "pneushield/core/error.hpp"

namespace pneushield {
namespace {

struct JobFunctions {
  const char* kind;
  int (*run)(const ExperimentConfig&, const RunContext&);
  void (*validate)(const ExperimentConfig&);
  KeyNumbersReader report;
};
constexpr JobFunctions kJobFunctions[] = {
    {"simulate", &RunSimulateJob, &ValidateSimulateJob, &SimulateReport},
    {"characterize", &RunCharacterizeJob, &ValidateCharacterizeJob, &CharacterizeReport},
    {"loops", &RunLoopsJob, &ValidateLoopsJob, &LoopsReport},
    {"fit", &RunFitJob, &ValidateFitJob, &FitReport},
    {"design", &RunDesignJob, &ValidateDesignJob, &DesignReport},
    {"explore", &RunExploreJob, &ValidateExploreJob, &ExploreReport},
    {"vehicle", &RunVehicleJob, &ValidateVehicleJob, &VehicleReport},
    {"contact", &RunContactJob, &ValidateContactJob, &ContactReport},
    {"uncertainty", &RunUncertaintyJob, &ValidateUncertaintyJob, &UncertaintyReport}};

std::vector<JobKind> MakeJobKinds() {
  std::vector<JobKind> kinds;
  for (const ExperimentKind& declared : ExperimentKindList()) {
    JobKind k;
    static_cast<ExperimentKind&>(k) = declared;
    for (const JobFunctions& f : kJobFunctions)
      if (declared.name == f.kind) {
        k.run = f.run;
        k.validate = f.validate;
        k.report = f.report;
      }
    PNEUSHIELD_CHECK(k.run && k.validate && k.report) << "kind \"" << declared.name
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
  const JobKind& kind = FindJobKind(config.kind);
  CheckVariantGridKeys(config);
  const int code = kind.run(config, context);
  // After the job's own outputs are in place (also when some did not converge: they are written and
  // marked), from those outputs alone.
  if (std::filesystem::is_directory(context.out_dir)) WriteHtmlReport(context.out_dir, kind.name, kind.report);
  return code;
}

void ValidateExperiment(const ExperimentConfig& config) {
  const JobKind& kind = FindJobKind(config.kind);
  CheckVariantGridKeys(config);
  kind.validate(config);
}

}  // namespace pneushield
