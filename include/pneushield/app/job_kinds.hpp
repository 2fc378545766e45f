#pragma once
// The job kinds of config/experiment_kinds.hpp (each declared once there: name, help, sections, variants,
// command line) with the run and validate functions src/app/job_kinds.cpp attaches to them. Dispatch
// (`run`, `reproduce`, the per-kind subcommands), `validate` and the CLI's subcommands and help all
// read this table.
#include <string>
#include <vector>

#include "pneushield/app/run_context.hpp"
#include "pneushield/config/experiment_kinds.hpp"
#include "pneushield/report/html_report.hpp"

namespace pneushield {

struct JobKind : ExperimentKind {
  int (*run)(const ExperimentConfig&, const RunContext&) = nullptr;
  // Parses every section `run` parses (each variant applied on the base config), runs nothing; throws
  // InputError with the message the run would give.
  void (*validate)(const ExperimentConfig&) = nullptr;
  // The key numbers of the run's report.html, read from the files the run wrote (app/job_reports.hpp).
  KeyNumbersReader report = nullptr;
};

// Every kind, in the order of ExperimentKindList().
const std::vector<JobKind>& JobKinds();
// The kind of that name; InputError naming the valid kinds otherwise.
const JobKind& FindJobKind(const std::string& name);

}  // namespace pneushield
