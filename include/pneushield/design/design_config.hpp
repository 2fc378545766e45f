#pragma once
// The `design` section of an experiment config (kind "design"), read strictly: every error names the
// key path, the value and the rule. Every key, its default and rule is declared once, in the key tables
// of design_config.cpp (`pneushield config-keys design design.weights design.constraints
// design.algorithm`, README "Config reference"). Outputs list the variables in name order (JSON objects
// are unordered); the target's forms are design/target.hpp's, the search's design/design_search.hpp's.
// The solver settings are the config's `solver` section, so a design's reported K' and C_eq equal
// what `characterize` prints for it.
#include <filesystem>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "pneushield/config/experiment.hpp"
#include "pneushield/design/design_search.hpp"
#include "pneushield/design/objective.hpp"
#include "pneushield/design/ride_target.hpp"
#include "pneushield/design/target.hpp"

namespace pneushield {

struct DesignConfig {
  DesignStudy study;  // base (windshield, base_fit applied), variables, counts, algorithm, start
  DesignTarget target;  // the files, maxwell or table form
  // The ride form (design.target.kind "ride"): the train of the top-level `vehicle` section in the loop; then
  // objective, weights and target_tolerance do not apply, and amplitudes_m, band_Hz, frequency_points
  // and constraints are those of the joint's K' and pressure checks.
  bool is_ride = false;
  RideTarget ride;
  std::vector<double> amplitudes_m = {0.001};
  double band_lo_Hz = 0.5, band_hi_Hz = 3.0;
  int frequency_points = 8;
  ObjectiveKind objective = ObjectiveKind::kRelativeLeastSquares;
  ObjectiveWeights weights;
  DesignConstraints constraints;
  double target_tolerance = 0.05;
  std::string base_fit;  // as given (empty: none)
  std::vector<std::string> base_fit_parameters;  // names taken from it
  SolverOptions solver;

  std::vector<double> BandFrequencies() const;
  // Data files read (target files, base_fit), for provenance.
  std::vector<std::string> DataFiles() const;
  // The design section with every default filled in (constraints that are off are omitted).
  nlohmann::json Resolved() const;
};

// Throws InputError naming design.<key>. Relative paths (target files, base_fit) resolve against
// base_dir (the working directory when empty).
DesignConfig ParseDesignConfig(const ExperimentConfig& config, const std::filesystem::path& base_dir = {});
// The weights of the K' and C_eq errors (`design.weights`, and `explore.weights`, which reads the same keys).
const KeyTable<ObjectiveWeights>& ObjectiveWeightKeys();
// The key tables of design, design.weights, design.constraints, design.algorithm (the ride target's:
// RideTargetKeyDocs).
std::vector<KeySectionDoc> DesignKeyDocs();

}  // namespace pneushield
