#pragma once
// Experiment configs (JSON): one file drives any command and reproduces it. Strict: unknown keys are
// errors naming their path; units are in the key names. Every key: README "Config reference".
#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "pneushield/config/experiment_kinds.hpp"
#include "pneushield/config/key_table.hpp"
#include "pneushield/config/model_sections.hpp"
#include "pneushield/model/maxwell_damper.hpp"
#include "pneushield/model/windshield.hpp"
#include "pneushield/sim/device.hpp"
#include "pneushield/sim/periodic_steady_state.hpp"

namespace pneushield {

enum class ModelFamily { kWindshield, kMaxwell };
ModelFamily ModelFamilyFromString(const std::string& name);  // "windshield", "maxwell"
std::string ToString(ModelFamily family);

struct ExcitationConfig {
  ExcitationMode mode = ExcitationMode::kLongitudinal;
  std::vector<double> frequencies_Hz;
  std::vector<double> amplitudes;  // m (longitudinal) or rad (yaw)
};

struct OutputOptions {
  bool loops = false;  // one loop CSV per condition
  bool plots = true;   // SVG plots through gnuplot (skipped with a warning when gnuplot is missing)
};

// A variant of the base experiment (kinds in KindsWithVariants()): a label and overrides merged over the
// base config (VariantConfig). A grid (`{"grid": ..., "label": "..."}`) expands into one of these per
// point of the Cartesian product, its values in `overrides["set"]`.
struct Variant {
  std::string label;
  nlohmann::json overrides;
};

// A grid of `variants` as written: where (for messages) and its keys in the order written. The
// variants it expanded to are in ExperimentConfig::variants; the grid keys are kept to check them
// against the key tables (app/config_keys.hpp, CheckVariantGridKeys), which the config reader does not
// know.
struct VariantGrid {
  std::string path;               // "variants.grid", or "variants[2].grid" for a grid in a list
  std::vector<std::string> keys;  // dotted keys, first = slowest
};

struct ExperimentConfig {
  std::string kind;  // one of ExperimentKinds() (config/experiment_kinds.hpp)
  std::string name;
  std::string description;
  ModelFamily model = ModelFamily::kWindshield;
  WindshieldParams windshield;
  MaxwellDamperParams damper;
  ExcitationConfig excitation;
  SolverOptions solver;
  OutputOptions output;
  std::vector<Variant> variants;          // grids expanded in place, in order
  std::vector<VariantGrid> variant_grids;  // the grids they came from
  // Sections owned by other modules, validated by them (data, fit, design, explore).
  nlohmann::json data, fit, design, explore, simulate;
  nlohmann::json vehicle, analysis;  // kind vehicle (README "Vehicle" keys), validated by the vehicle job
  nlohmann::json contact;            // kind contact (the keys of vehicle.contact), validated by the contact job
  nlohmann::json uncertainty;        // kind uncertainty, validated by the uncertainty job
  nlohmann::json raw;  // after --set overrides, before defaults
  std::filesystem::path source;  // config file, empty for in-memory configs

  Device MakeDevice() const;
  // All keys with defaults filled in (config.resolved.json); re-reading it gives the same experiment.
  nlohmann::json Resolved() const;
};

// Applies "key.path=value" (value parsed as JSON, else taken as a string). Throws InputError.
void ApplyOverride(nlohmann::json* config, const std::string& assignment);
// The raw config of one variant: base.raw without `variants`, the variant's overrides merged over it
// (JSON merge patch), then each entry of its `set` ({"dotted.key": value}) applied like --set. Throws
// InputError (set.<key>: ...) for a key no variant may override (kind, variants).
nlohmann::json VariantConfig(const ExperimentConfig& base, const Variant& variant);

// Parses and validates the common sections; module sections are kept raw. Variant grids are expanded
// (see ExpandVariants). A grid object (`"grid": {"a": [...], "b": [...]}`) is taken in the key order of
// `config`: nlohmann::json sorts keys, so a config text must be read by ParseExperimentText (or
// LoadExperiment), which keeps the order written; the array form (`"grid": [{"key": "a", "values":
// [...]}, ...]`) has its order in any JSON.
ExperimentConfig ParseExperiment(const nlohmann::json& config, const std::filesystem::path& source = {});
// Reads the file (InputError naming file:line:column on a JSON syntax error), applies overrides, parses.
ExperimentConfig LoadExperiment(const std::filesystem::path& file, const std::vector<std::string>& overrides = {});
nlohmann::json ReadJsonFile(const std::filesystem::path& file);
// An experiment config's JSON from its text, as LoadExperiment reads it: like nlohmann::json::parse,
// except that every variant grid object (`variants.grid`, `variants[i].grid`) with more than one key is
// rewritten to the array form in the order the keys are written. `where` prefixes syntax errors
// ("<where>:line:column: invalid JSON (...)").
nlohmann::json ParseExperimentText(const std::string& text, const std::string& where = "config");

// The label of a grid value: strings without quotes, numbers in the shortest form that reads back
// (0.03, 300, 1e-05), true/false, null; arrays and objects as compact JSON.
std::string GridValueText(const nlohmann::json& value);

nlohmann::json ToJson(const SolverOptions& options);
nlohmann::json ToJson(const ExcitationConfig& excitation);
nlohmann::json ToJson(const OutputOptions& output);
SolverOptions ParseSolver(const nlohmann::json& section, const std::string& path);
ExcitationConfig ParseExcitation(const nlohmann::json& section, const std::string& path);
OutputOptions ParseOutput(const nlohmann::json& section, const std::string& path);

// The key tables of the top level ("top": kind, name, model, the sections, variants), of the model
// sections (config/model_sections.hpp) and of excitation, solver and output: one declaration per key
// drives their reading, unknown-key errors, ToJson and docs.
std::vector<KeySectionDoc> ExperimentKeyDocs();

}  // namespace pneushield
