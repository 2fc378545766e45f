#pragma once
// The `design` section of an experiment config (kind "design"), read strictly: every error names the
// key path, the value and the rule. Keys (defaults in brackets):
//   variables        {"<name>": [lo, hi], ...}  continuous design variables, 0 < lo < hi, from
//                    orifice_diameter_m, main_volume_m3, aux_volume_m3, effective_area_m2,
//                    charge_gauge_pressure_Pa; every other parameter from windshield.subunit, or from
//                    the fit.json named by base_fit. Outputs list the variables in name order
//                    (JSON objects are unordered).
//   subunit_count    [min, max] (or one integer), enumerated exactly  [windshield.subunit_count]
//   target           {"files": [...]} | {"maxwell": {...}} | {"table": [...]} (design/target.hpp)
//   amplitudes_m     stroke amplitudes of the target                             [[0.001]]
//   band_Hz          [lo, hi]                                                    [[0.5, 3.0]]
//   frequency_points log-spaced band points                                      [8]
//   objective        "relative_least_squares" | "minimax"                        ["relative_least_squares"]
//                    (minimax is non-smooth: polish it with LN_SBPLX or LN_NELDERMEAD, not LN_BOBYQA)
//   weights          {"stiffness": w_K, "damping": w_C}                          [{1, 1}]
//   constraints      {"max_total_volume_m3", "min_pressure_ratio", "max_pressure_swing_Pa"} [off]
//   target_tolerance the target counts as met when the worst relative K' and C_eq errors over
//                    the band are both <= this                                   [0.05]
//   algorithm        {"global", "local", "global_evaluations", "local_evaluations", "seed", "xtol_rel",
//                     "ftol_rel", "ftol_abs", "stop_objective", "local_initial_step",
//                     "constraint_penalty"}  (design/design_search.hpp)
//   start            {"<name>": value} start of a local-only search              [geometric centre]
//   base_fit         path of a fit.json whose parameters.<name>.value override windshield.subunit
// The solver settings are the config's `solver` section, so a design's reported K' and C_eq equal
// what `characterize` prints for it.
#include <filesystem>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "pneushield/config/experiment.hpp"
#include "pneushield/design/design_search.hpp"
#include "pneushield/design/objective.hpp"
#include "pneushield/design/target.hpp"

namespace pneushield {

struct DesignConfig {
  DesignStudy study;  // base (windshield, base_fit applied), variables, counts, algorithm, start
  DesignTarget target;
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
// The key tables of design, design.weights, design.constraints, design.algorithm.
std::vector<KeySectionDoc> DesignKeyDocs();

}  // namespace pneushield
