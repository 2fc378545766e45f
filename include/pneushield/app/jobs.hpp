#pragma once
// One function per command. Each reads its own config sections strictly (ObjectReader), writes all
// outputs through a StagedOutput (nothing partial on failure), writes the run records, and returns
// its exit code (kExitOk, or kExitNotConverged with outputs written and marked).
#include <filesystem>
#include <string>
#include <vector>

#include "pneushield/app/run_context.hpp"
#include "pneushield/config/key_table.hpp"

namespace pneushield {

// Each kind's run and validate function, registered in src/app/job_kinds.cpp. Validate parses every
// config section the run parses (variants applied on the base config) and runs nothing; it throws the
// InputError the run would throw.
int RunSimulateJob(const ExperimentConfig& config, const RunContext& context);
void ValidateSimulateJob(const ExperimentConfig& config);
int RunCharacterizeJob(const ExperimentConfig& config, const RunContext& context);
void ValidateCharacterizeJob(const ExperimentConfig& config);
int RunLoopsJob(const ExperimentConfig& config, const RunContext& context);
void ValidateLoopsJob(const ExperimentConfig& config);
int RunFitJob(const ExperimentConfig& config, const RunContext& context);
void ValidateFitJob(const ExperimentConfig& config);
int RunDesignJob(const ExperimentConfig& config, const RunContext& context);
void ValidateDesignJob(const ExperimentConfig& config);
int RunExploreJob(const ExperimentConfig& config, const RunContext& context);
void ValidateExploreJob(const ExperimentConfig& config);
int RunVehicleJob(const ExperimentConfig& config, const RunContext& context);
void ValidateVehicleJob(const ExperimentConfig& config);
int RunContactJob(const ExperimentConfig& config, const RunContext& context);
void ValidateContactJob(const ExperimentConfig& config);
// The contact job's sections for `config-keys`.
std::vector<KeySectionDoc> ContactJobKeyDocs();
int RunUncertaintyJob(const ExperimentConfig& config, const RunContext& context);
void ValidateUncertaintyJob(const ExperimentConfig& config);
// The uncertainty job's sections for `config-keys`.
std::vector<KeySectionDoc> UncertaintyJobKeyDocs();

// The validate function of the config's kind (`pneushield validate`). Throws InputError.
void ValidateExperiment(const ExperimentConfig& config);

// `pneushield merge --out DIR SHARD_DIR...`
int RunMergeCommand(const std::vector<std::filesystem::path>& shard_dirs, const RunContext& context);
// `pneushield reproduce DIR [--out NEW_DIR]`: re-run DIR/config.resolved.json and compare tables.
int RunReproduceCommand(const std::filesystem::path& finished_run, const RunContext& context);

}  // namespace pneushield
