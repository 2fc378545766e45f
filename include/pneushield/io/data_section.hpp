#pragma once
// The `data` config section shared by loops, fit and design (measured targets):
//   data.files       glob pattern or list of patterns (relative to the working directory)
//   data.columns     column mapping for files without a header: [{"column": 0 | "name", "quantity":
//                    "time" | "displacement" | "force" | "velocity" | "pressure" | "ignore", "unit": "mm"}]
//   data.force_sign  +1 or -1 (flip a force recorded as a reaction)
//   data.preprocess  {phase_bins, transient_tolerance, drift_warning_fraction, min_cycles,
//                     min_samples_per_cycle, min_explained_variance, motion_threshold}
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "pneushield/config/key_table.hpp"
#include "pneushield/io/measurement_csv.hpp"
#include "pneushield/preprocess/loop_preprocess.hpp"

namespace pneushield {

struct DataSection {
  std::vector<std::string> patterns;
  std::vector<std::string> files;  // expanded, sorted
  MeasurementReadOptions read;
  PreprocessOptions preprocess;
};

// Strict: unknown keys are errors naming their path. Globs are expanded here (a pattern matching
// nothing is an error naming it).
DataSection ParseDataSection(const nlohmann::json& section, const std::string& path);
// Resolved form: the expanded file list replaces the patterns, so a re-run reads the same files.
nlohmann::json ToJson(const DataSection& data);
// The key tables of data and data.preprocess (README "Config reference", `pneushield config-keys`).
std::vector<KeySectionDoc> DataKeyDocs();

// Reads and preprocesses every file (in parallel, results in file order). The first bad file throws
// its InputError ("<file>:<line>: ...").
std::vector<PreprocessedLoop> LoadMeasuredLoops(const DataSection& data, int threads);

}  // namespace pneushield
