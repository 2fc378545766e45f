#pragma once
// `pneushield config-keys`: the config-key tables printed from the code's own key declarations
// (config/key_table.hpp), and the README's copies of them kept equal to what the code declares.
#include <ostream>
#include <string>
#include <vector>

#include "pneushield/config/experiment.hpp"
#include "pneushield/config/key_table.hpp"

namespace pneushield {

// simulate.measurement (src/app/simulate_job.cpp).
std::vector<KeySectionDoc> SimulateKeyDocs();
// analysis, analysis.eigen, analysis.frequency_domain, analysis.time_domain of kind "vehicle"
// (src/app/vehicle_job_config.cpp).
std::vector<KeySectionDoc> VehicleAnalysisKeyDocs();
// Every declared section, in the README's order.
std::vector<KeySectionDoc> ConfigKeySections();

// The reason a dotted key (`vehicle.contact.conicity`) is no config key that kind `kind` reads, or ""
// when it is one. Checked against the key tables down to the deepest declared section; below a key
// whose content the tables do not declare (e.g. `design.variables.<name>`), the job's own reader checks.
std::string UnknownConfigKeyReason(const std::string& kind, const std::string& dotted_key);
// InputError "<grid path>.<key>: unknown key ..." for the first grid key of config.variant_grids that
// UnknownConfigKeyReason refuses.
void CheckVariantGridKeys(const ExperimentConfig& config);

// The line that marks a generated table in a Markdown file: "<!-- config-keys <path> -->"; the table
// follows it on the next lines.
std::string ConfigKeysMarker(const std::string& path);
// `markdown` with the table after every marker replaced by the one the code declares. InputError for a
// marker naming no declared section.
std::string UpdateConfigKeyTables(const std::string& markdown);
// The declared sections without a marker in `markdown`.
std::vector<std::string> SectionsWithoutMarker(const std::string& markdown);

// Prints "### `<path>`" and the table of each section in `paths` (every section when empty).
// --update FILE: rewrites the marked tables of FILE; --check FILE: exit 1 naming the first stale or
// missing table. InputError for an unknown section.
int RunConfigKeysCommand(const std::vector<std::string>& paths, const std::string& update_file,
                         const std::string& check_file, std::ostream& out);

}  // namespace pneushield
