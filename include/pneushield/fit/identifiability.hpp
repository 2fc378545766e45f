#pragma once
// Identifiability of a least-squares fit from its weighted Jacobian J (residuals x parameters, in the
// fitted coordinates: ln(value) for log-scaled parameters, value/scale otherwise). The singular
// values of J say how strongly the data pin each direction in parameter space; the right singular
// vector of the smallest one is the combination the data determine worst. With residual standard
// deviation s, the standard error along that direction is s/sigma_min (in fitted coordinates, so
// 0.1 means +-10 % for log-scaled parameters).
#include <string>
#include <vector>

namespace pneushield {

struct IdentifiabilityOptions {
  // sigma_min/sigma_max below this is a numerical null space (rank deficiency). Matches the
  // default of ceres::Covariance's DENSE_SVD test, sqrt(1e-14).
  double rank_tolerance = 1e-7;
  // Standard error along the weakest direction above which the parameters involved are reported as
  // not separable (1 = a factor e for log-scaled parameters), and above which they are reported
  // as poorly determined.
  double not_determined_std_error = 1.0;
  double poorly_determined_std_error = 0.1;
  // Component magnitude of a unit singular vector from which a parameter counts as involved.
  double involvement = 0.2;
  // |correlation| from which a pair is reported as strongly correlated.
  double strong_correlation = 0.99;
};

struct DirectionComponent {
  std::string parameter;
  std::string coordinate;  // "ln(discharge_coefficient)" or "effective_area_slope_m/2"
  double component = 0.0;  // of the unit vector
};

struct IdentifiabilityReport {
  std::vector<double> singular_values;  // descending
  double condition_number = 0.0;        // sigma_max/sigma_min (infinity when sigma_min = 0)
  std::vector<DirectionComponent> weakest_direction;  // all parameters, largest |component| first
  std::string weakest_direction_text;   // "+0.894 ln(discharge_coefficient) -0.447 ln(orifice_diameter_m)"
  double weakest_direction_std_error = 0.0;  // s/sigma_min, fitted coordinates
  int rank = 0;                         // numerical rank of J
  bool rank_deficient = false;
  bool identifiable = true;             // not rank deficient and the weakest direction is determined
  std::vector<std::string> involved;    // parameters in the null space / weakest direction
  std::vector<std::string> warnings;    // plain language
};

// jacobian: row-major rows x names.size(). scales: the linear coordinates' scale (ignored for log
// parameters). residual_std: s = sqrt(2*cost/(dof)). correlation (optional, row-major P x P, may be
// empty): adds warnings for strongly correlated pairs.
IdentifiabilityReport AnalyzeIdentifiability(const std::vector<double>& jacobian, std::size_t rows,
                                             const std::vector<std::string>& names, const std::vector<bool>& log_scale,
                                             const std::vector<double>& scales, double residual_std,
                                             const std::vector<double>& correlation = {},
                                             const IdentifiabilityOptions& options = {});

}  // namespace pneushield
