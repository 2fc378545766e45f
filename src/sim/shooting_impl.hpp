#pragma once
// Shared by the periodic-steady-state solvers in sim/.
#include <Eigen/Dense>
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

}  // namespace pneushield::sim_internal
