#include "pneushield/fit/identifiability.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>

#include "pneushield/core/error.hpp"

namespace pneushield {
namespace {

std::string Fixed(double value, int digits) {
  char buffer[64];
  std::snprintf(buffer, sizeof buffer, "%.*f", digits, value);
  return buffer;
}

std::string Percent(double fraction) {
  char buffer[64];
  std::snprintf(buffer, sizeof buffer, "%.3g %%", 100.0 * fraction);
  return buffer;
}

std::string JoinAnd(const std::vector<std::string>& items) {
  std::string out;
  for (std::size_t i = 0; i < items.size(); ++i) {
    if (i > 0) out += i + 1 == items.size() ? " and " : ", ";
    out += items[i];
  }
  return out;
}

}  // namespace

IdentifiabilityReport AnalyzeIdentifiability(const std::vector<double>& jacobian, std::size_t rows,
                                             const std::vector<std::string>& names, const std::vector<bool>& log_scale,
                                             const std::vector<double>& scales, double residual_std,
                                             const std::vector<double>& correlation,
                                             const IdentifiabilityOptions& options) {
  const std::size_t p = names.size();
  PNEUSHIELD_CHECK(jacobian.size() == rows * p) << "jacobian " << jacobian.size() << " != " << rows << " x " << p;
  PNEUSHIELD_CHECK(log_scale.size() == p && scales.size() == p) << "one coordinate per parameter";
  IdentifiabilityReport report;
  if (p == 0 || rows == 0) return report;
  const Eigen::Map<const Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>> j(
      jacobian.data(), static_cast<Eigen::Index>(rows), static_cast<Eigen::Index>(p));
  const Eigen::JacobiSVD<Eigen::MatrixXd> svd(j, Eigen::ComputeFullV);
  const Eigen::VectorXd& sigma = svd.singularValues();
  const Eigen::Index k = sigma.size();
  for (Eigen::Index i = 0; i < k; ++i) report.singular_values.push_back(sigma(i));
  // Fewer residuals than parameters: the missing singular values are zero.
  while (report.singular_values.size() < p) report.singular_values.push_back(0.0);
  const double sigma_max = report.singular_values.front();
  const double sigma_min = report.singular_values.back();
  report.condition_number = sigma_min > 0.0 ? sigma_max / sigma_min : std::numeric_limits<double>::infinity();
  report.rank = 0;
  for (double s : report.singular_values)
    if (sigma_max > 0.0 && s > options.rank_tolerance * sigma_max) ++report.rank;
  report.rank_deficient = report.rank < static_cast<int>(p);
  report.weakest_direction_std_error =
      sigma_min > 0.0 ? residual_std / sigma_min : std::numeric_limits<double>::infinity();

  auto coordinate = [&](std::size_t i) {
    return log_scale[i] ? "ln(" + names[i] + ")" : names[i] + "/" + FormatNumber(scales[i]);
  };
  // Weakest direction: the last right singular vector, sign fixed so its largest component is positive.
  const Eigen::MatrixXd& v = svd.matrixV();
  Eigen::VectorXd weakest = v.col(static_cast<Eigen::Index>(p) - 1);
  Eigen::Index largest = 0;
  weakest.cwiseAbs().maxCoeff(&largest);
  if (weakest(largest) < 0.0) weakest = -weakest;
  std::vector<std::size_t> order(p);
  for (std::size_t i = 0; i < p; ++i) order[i] = i;
  std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
    return std::abs(weakest(static_cast<Eigen::Index>(a))) > std::abs(weakest(static_cast<Eigen::Index>(b)));
  });
  for (std::size_t i : order) {
    const double c = weakest(static_cast<Eigen::Index>(i));
    report.weakest_direction.push_back({names[i], coordinate(i), c});
    if (std::abs(c) >= 0.005) report.weakest_direction_text += (report.weakest_direction_text.empty() ? "" : " ") +
                                                              std::string(c >= 0 ? "+" : "-") + Fixed(std::abs(c), 3) + " " +
                                                              coordinate(i);
  }
  // Involved: parameters in the numerical null space (all its directions) or in the weakest direction.
  std::vector<bool> involved(p, false);
  const int first_null = report.rank_deficient ? report.rank : static_cast<int>(p) - 1;
  for (int col = first_null; col < static_cast<int>(p); ++col)
    for (std::size_t i = 0; i < p; ++i)
      if (std::abs(v(static_cast<Eigen::Index>(i), col)) >= options.involvement) involved[i] = true;
  for (std::size_t i : order)
    if (involved[i]) report.involved.push_back(names[i]);

  const bool not_determined = report.rank_deficient || report.weakest_direction_std_error > options.not_determined_std_error;
  report.identifiable = !not_determined;
  const std::string who = report.involved.size() == 1 ? report.involved[0] : JoinAnd(report.involved);
  if (not_determined) {
    if (report.involved.size() == 1) {
      report.warnings.push_back(who + " is not determined by these data: changing it leaves the simulated loops " +
                                std::string(report.rank_deficient ? "unchanged" : "almost unchanged") +
                                "; fix it or add tests that are sensitive to it");
    } else {
      report.warnings.push_back(
          who + " cannot be separated by these data: the fit determines only a combination of them (moving along " +
          report.weakest_direction_text + " leaves the simulated loops " +
          (report.rank_deficient ? "unchanged" : "almost unchanged") +
          "); fix all but one of them, or add tests that tell them apart");
    }
  } else if (report.weakest_direction_std_error > options.poorly_determined_std_error) {
    report.warnings.push_back((report.involved.size() == 1 ? who + " is" : who + " are") +
                              " poorly determined: the weakest combination (" + report.weakest_direction_text +
                              ") has a standard error of " + Percent(report.weakest_direction_std_error) +
                              " in fitted coordinates");
  }
  if (correlation.size() == p * p) {
    for (std::size_t a = 0; a < p; ++a)
      for (std::size_t b = a + 1; b < p; ++b) {
        const double r = correlation[a * p + b];
        if (std::isfinite(r) && std::abs(r) >= options.strong_correlation)
          report.warnings.push_back(names[a] + " and " + names[b] + " are strongly correlated (" + Fixed(r, 4) +
                                    "): their estimates trade off against each other");
      }
  }
  return report;
}

}  // namespace pneushield
