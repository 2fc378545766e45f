#pragma once
// The ride form of a design target (`design.target.kind: "ride"`): instead of matching a stiffness and
// damping curve, the design minimises ride indices of the train the windshield joins (the top-level
// `vehicle` section, at `analysis.speeds_km_h`), subject to the bellow's travel, the joint's stiffness,
// the space for auxiliary chambers and design.constraints (volume, pressure ratio, pressure swing).
//
//   "target": {"kind": "ride",
//              "objective": {"combine": "max" | "sum", "over_speeds": "max" | "mean",
//                            "terms": [{"car": "M2" | "motor" | "trailer" | "any",
//                                       "quantity": "sperling_lateral" | ... | "rms_az",
//                                       "weight": 1, "reference": 1}]},
//              "constraints": {"max_stroke_m", "min_k_storage_N_per_m", "max_k_storage_N_per_m",
//                              "max_total_aux_volume_m3"},
//              "search_grid": {"f_min_Hz": 0.1, "f_max_Hz": 20, "df_Hz": 0.05},
//              "verify_time_domain": true, "map_points": 7,
//              "robust": {"fit_experiment": FILE | "fit_result": FILE, "samples": 8, "seed": 1, "quantile": 0.9}}
//
// Objective: per term t and speed v the value q_t(v) (a car's floor-centre Sperling index or RMS
// acceleration from the frequency domain; a car type or "any" takes the worst of its cars), reduced over
// the speeds (max or mean) to Q_t, then J = max_t or sum_t of w_t Q_t / r_t. This file holds the config
// and that arithmetic; the train in the loop is the design job's (src/app/ride_design.hpp).
#include <cstdint>
#include <limits>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "pneushield/config/key_table.hpp"

namespace pneushield {

enum class RideQuantity { kSperlingLateral, kSperlingVertical, kRmsAx, kRmsAy, kRmsAz };
std::string ToString(RideQuantity quantity);  // "sperling_lateral", ..., "rms_az"
enum class RideCombine { kMax, kSum };
std::string ToString(RideCombine combine);  // "max", "sum"
enum class RideSpeedReduction { kMax, kMean };
std::string ToString(RideSpeedReduction reduction);  // "max", "mean"

struct RideTerm {
  std::string car = "motor";  // a car label ("M2"), a car type ("motor", "trailer") or "any"
  RideQuantity quantity = RideQuantity::kSperlingLateral;
  double weight = 1.0;
  double reference = 1.0;  // the term's normaliser (its unit: W or m/s^2)
};

struct RideConstraints {
  // Each subunit's stroke amplitude sqrt(2) sigma (frequency domain, every joint and speed) <= this.
  double max_stroke_m = std::numeric_limits<double>::infinity();
  // The windshield's K' over design.band_Hz at design.amplitudes_m within [min, max].
  double min_k_storage_N_per_m = 0.0;
  double max_k_storage_N_per_m = std::numeric_limits<double>::infinity();
  // N * Vb (the space the auxiliary chambers take) <= this.
  double max_total_aux_volume_m3 = std::numeric_limits<double>::infinity();
};

// The frequency grid of the search (coarse, for speed); the returned design is re-evaluated on the
// analysis grid (analysis.frequency_domain).
struct RideSearchGrid {
  double f_min_Hz = 0.1, f_max_Hz = 20.0, df_Hz = 0.05;
};

// The robust objective (`design.target.robust`): each design's J is the `quantile` of J over `samples`
// Latin-hypercube samples of a fit's parameters in its covariance (the uncertainty job's sampling), the same
// samples for every design; each sample's subunit is the design's with the fitted parameters replaced.
struct RideRobust {
  std::string fit_result, fit_experiment;  // exactly one; absolute once parsed
  int samples = 8;
  std::uint64_t seed = 1;
  double quantile = 0.9;
};

struct RideTarget {
  std::string path = "design.target";
  RideCombine combine = RideCombine::kMax;
  RideSpeedReduction over_speeds = RideSpeedReduction::kMax;
  std::vector<RideTerm> terms;
  RideConstraints constraints;
  RideSearchGrid search_grid;
  bool verification = true;  // time domain of the optimum against the reference variants
  int map_points = 7;        // heat map over (orifice, auxiliary volume) at the returned count: points per axis; 0 = none
  std::optional<RideRobust> robust;  // absent: the nominal objective

  nlohmann::json ToJson() const;
  // Q_t per term (reduced over speeds) from values[t][speed].
  std::vector<double> ReduceOverSpeeds(const std::vector<std::vector<double>>& values) const;
  // J from Q_t.
  double Combine(const std::vector<double>& reduced) const;
};

// True when the target object is the ride form ({"kind": "ride", ...}).
bool IsRideTarget(const nlohmann::json& target);
// Throws InputError naming <path>.<key>, the value and the rule.
RideTarget ParseRideTarget(const nlohmann::json& section, const std::string& path);
std::vector<KeySectionDoc> RideTargetKeyDocs();

}  // namespace pneushield
