#pragma once
// Shared by the periodic-steady-state solvers in sim/.
#include <Eigen/Dense>
#include <algorithm>
#include <vector>

#include "pneushield/model/force_element.hpp"

namespace pneushield::sim_internal {

// Selection matrix of the (linear) shooting coordinates: z = P * state.
inline Eigen::MatrixXd ShootingSelection(const ForceElement& element) {
  const int n = element.StateSize();
  const int m = element.ShootingSize();
  Eigen::MatrixXd selection(m, n);
  std::vector<double> unit(static_cast<std::size_t>(n)), z(static_cast<std::size_t>(m));
  for (int j = 0; j < n; ++j) {
    std::fill(unit.begin(), unit.end(), 0.0);
    unit[static_cast<std::size_t>(j)] = 1.0;
    element.ShootingFromState(unit.data(), z.data());
    for (int i = 0; i < m; ++i) selection(i, j) = z[static_cast<std::size_t>(i)];
  }
  return selection;
}

// Minimum of a smooth periodic signal from uniform samples: the lowest sample refined by the minimum
// of the quartic through it and its two neighbours on each side (value error O(h^5); the parabola
// through three samples left 2e-5 on a 10 Hz pressure swing at 256 samples), so the extreme does not
// depend on the loop's sample count.
inline double PeriodicMinimum(const std::vector<double>& v) {
  const std::size_t m = v.size();
  if (m == 0) return 0.0;
  const std::size_t j = static_cast<std::size_t>(std::min_element(v.begin(), v.end()) - v.begin());
  if (m < 5) return v[j];
  const double a = v[(j + m - 2) % m], b = v[(j + m - 1) % m], c = v[j], d = v[(j + 1) % m], e = v[(j + 2) % m];
  // p(s) = c + c1 s + c2 s^2 + c3 s^3 + c4 s^4 in units of the sample spacing, exact through the five.
  const double c1 = (a - 8.0 * b + 8.0 * d - e) / 12.0;
  const double c2 = (-a + 16.0 * b - 30.0 * c + 16.0 * d - e) / 24.0;
  const double c3 = (-a + 2.0 * b - 2.0 * d + e) / 12.0;
  const double c4 = (a - 4.0 * b + 6.0 * c - 4.0 * d + e) / 24.0;
  if (!(c2 > 0.0)) return c;
  double s = std::clamp(-c1 / (2.0 * c2), -1.0, 1.0);
  for (int iteration = 0; iteration < 4; ++iteration) {
    const double slope = c1 + s * (2.0 * c2 + s * (3.0 * c3 + s * 4.0 * c4));
    const double curvature = 2.0 * c2 + s * (6.0 * c3 + s * 12.0 * c4);
    if (!(curvature > 0.0)) break;
    s = std::clamp(s - slope / curvature, -1.0, 1.0);
  }
  const double refined = c + s * (c1 + s * (c2 + s * (c3 + s * c4)));
  return std::min(c, refined);
}

}  // namespace pneushield::sim_internal
