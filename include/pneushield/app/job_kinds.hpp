#pragma once
// The job kinds, each registered once in src/app/job_kinds.cpp: its name (the config's `kind` and the
// subcommand `pneushield <name>`), help line, config sections, run and validate functions and its
// command-line extras. Dispatch (`run`, `reproduce`, the per-kind subcommands), `validate` and the
// CLI's subcommands and help all read this table. The parsing facts of a kind (whether it takes
// `variants`, whether it needs an excitation grid) sit next to the kind names in config/experiment.cpp,
// which this registry must match (checked on first use).
#include <string>
#include <vector>

#include "pneushield/app/run_context.hpp"

namespace pneushield {

// A flag of a kind's subcommand that stands for a config override (`simulate --measurement-csv`).
struct KindFlag {
  std::string name;        // "--measurement-csv"
  std::string help;
  std::string assignment;  // applied like --set: "simulate.measurement.enabled=true"
};

struct JobKind {
  std::string name;
  std::string help;                   // one line for `pneushield --help`
  std::vector<std::string> sections;  // module config sections the job reads (their errors name the config file)
  int (*run)(const ExperimentConfig&, const RunContext&) = nullptr;
  // Parses every section `run` parses (each variant applied on the base config), runs nothing; throws
  // InputError with the message the run would give.
  void (*validate)(const ExperimentConfig&) = nullptr;
  // Command line. files_key: the subcommand also takes data files as arguments, which fill this key
  // (then --config is optional and --out required).
  std::string files_key;
  std::string files_help;
  bool shardable = false;  // --shard i/N
  std::vector<KindFlag> flags;

  bool takes_variants() const;  // from config's kind rules
};

// Every kind, in the order of ExperimentKinds().
const std::vector<JobKind>& JobKinds();
// The registered kind of that name; InputError naming the valid kinds otherwise.
const JobKind& FindJobKind(const std::string& name);

}  // namespace pneushield
