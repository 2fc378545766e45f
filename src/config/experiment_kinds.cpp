// The job kinds: one entry each. A new kind is one entry here and its job file (src/app/<kind>_job.cpp
// with its Run and Validate functions, declared in app/jobs.hpp, attached in src/app/job_kinds.cpp);
// its module sections are top-level keys (src/config/experiment.cpp, TopKeys); see README "Development".
#include "pneushield/config/experiment_kinds.hpp"

namespace pneushield {
namespace {

std::vector<ExperimentKind> MakeExperimentKinds() {
  std::vector<ExperimentKind> kinds;
  {
    ExperimentKind k;
    k.name = "simulate";
    k.help = "periodic steady-state loops at given conditions (and synthetic test-rig CSVs)";
    k.sections = {"simulate"};
    k.needs_excitation_grid = true;
    k.flags = {{"--measurement-csv", "also write lab-style measurement CSVs (settings under simulate.measurement)",
                "simulate.measurement.enabled=true"}};
    kinds.push_back(k);
  }
  {
    ExperimentKind k;
    k.name = "characterize";
    k.help = "dynamic characteristics over a frequency x amplitude grid";
    k.takes_variants = true;
    k.needs_excitation_grid = true;
    kinds.push_back(k);
  }
  {
    ExperimentKind k;
    k.name = "loops";
    k.help = "metrics of measured loops (CSV files or a loops config)";
    k.sections = {"data"};
    k.files_key = "data.files";
    k.files_help = "measurement CSV files with a header row";
    kinds.push_back(k);
  }
  {
    ExperimentKind k;
    k.name = "fit";
    k.help = "identify model parameters from measured loops (Ceres)";
    k.sections = {"fit", "data"};
    kinds.push_back(k);
  }
  {
    ExperimentKind k;
    k.name = "design";
    k.help = "search orifice, volumes and subunit count for a stiffness/damping or a ride target (NLopt)";
    k.sections = {"design", "vehicle", "analysis"};  // vehicle, analysis: the ride target's train
    kinds.push_back(k);
  }
  {
    ExperimentKind k;
    k.name = "explore";
    k.help = "design-space sweep: journaled, resumable, shardable";
    k.sections = {"explore"};
    k.shardable = true;
    kinds.push_back(k);
  }
  {
    ExperimentKind k;
    k.name = "vehicle";
    k.help = "train ride comfort, stability and vibration with the windshield (time and frequency domain)";
    k.sections = {"vehicle", "analysis"};
    k.takes_variants = true;
    kinds.push_back(k);
  }
  {
    ExperimentKind k;
    k.name = "contact";
    k.help = "wheel-rail contact of a profile pair: geometry, Hertz and Kalker, equivalent conicity (EN 15302)";
    k.sections = {"contact", "analysis"};
    k.takes_variants = true;
    kinds.push_back(k);
  }
  {
    ExperimentKind k;
    k.name = "uncertainty";
    k.help = "a fit's covariance carried to K', C_eq and the train's ride; the rig test that shrinks it most";
    k.sections = {"uncertainty", "vehicle", "analysis"};
    k.needs_excitation_grid = true;
    kinds.push_back(k);
  }
  return kinds;
}

std::vector<std::string> Names(bool only_with_variants) {
  std::vector<std::string> names;
  for (const auto& k : ExperimentKindList())
    if (!only_with_variants || k.takes_variants) names.push_back(k.name);
  return names;
}

}  // namespace

const std::vector<ExperimentKind>& ExperimentKindList() {
  static const std::vector<ExperimentKind> kinds = MakeExperimentKinds();
  return kinds;
}

const ExperimentKind* FindExperimentKind(const std::string& name) {
  for (const auto& k : ExperimentKindList())
    if (k.name == name) return &k;
  return nullptr;
}

const std::vector<std::string>& ExperimentKinds() {
  static const std::vector<std::string> names = Names(false);
  return names;
}

const std::vector<std::string>& KindsWithVariants() {
  static const std::vector<std::string> names = Names(true);
  return names;
}

}  // namespace pneushield
