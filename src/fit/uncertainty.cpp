#include "pneushield/fit/uncertainty.hpp"

#include <gsl/gsl_cdf.h>

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>

#include "pneushield/core/error.hpp"
#include "pneushield/explore/sampler.hpp"

namespace pneushield {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

using Matrix = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

Eigen::Map<const Matrix> AsMatrix(const std::vector<double>& values, int dimension) {
  PNEUSHIELD_CHECK(values.size() == static_cast<std::size_t>(dimension) * dimension)
      << values.size() << " values for a " << dimension << " x " << dimension << " matrix";
  return Eigen::Map<const Matrix>(values.data(), dimension, dimension);
}

int DimensionOf(const std::vector<double>& square) {
  const int n = static_cast<int>(std::lround(std::sqrt(static_cast<double>(square.size()))));
  PNEUSHIELD_CHECK(static_cast<std::size_t>(n) * n == square.size()) << square.size() << " values: not a square matrix";
  return n;
}

}  // namespace

std::vector<std::vector<double>> LatinHypercubeNormal(int dimension, int count, std::uint64_t seed) {
  SamplerOptions options;
  options.type = SamplerType::kLatinHypercube;
  options.count = count;
  options.seed = seed;
  std::vector<std::vector<double>> points = SampleUnitCube(dimension, options);
  for (auto& point : points)
    for (double& u : point) {
      // The unit-cube sampler returns [0, 1): a draw of exactly 0 (probability 2^-53) would map to
      // -infinity, so it moves to its stratum's middle.
      if (!(u > 0.0)) u = 0.5 / count;
      u = gsl_cdf_ugaussian_Pinv(u);
    }
  return points;
}

std::vector<double> CholeskyFactor(const std::vector<double>& covariance, int dimension) {
  const Eigen::LLT<Matrix> llt(AsMatrix(covariance, dimension));
  if (llt.info() != Eigen::Success) return {};
  const Matrix lower = llt.matrixL();
  return std::vector<double>(lower.data(), lower.data() + lower.size());
}

std::vector<std::vector<double>> CorrelatedSamples(const std::vector<double>& mean, const std::vector<double>& cholesky,
                                                   const std::vector<std::vector<double>>& standard_normal) {
  const int n = static_cast<int>(mean.size());
  const auto l = AsMatrix(cholesky, n);
  std::vector<std::vector<double>> out;
  out.reserve(standard_normal.size());
  for (const auto& z : standard_normal) {
    PNEUSHIELD_CHECK(z.size() == mean.size()) << z.size() << " coordinates for " << n;
    const Eigen::VectorXd x = Eigen::Map<const Eigen::VectorXd>(mean.data(), n) + l * Eigen::Map<const Eigen::VectorXd>(z.data(), n);
    out.emplace_back(x.data(), x.data() + n);
  }
  return out;
}

double ConfidenceRadiusSquared(double confidence, int dimension) {
  PNEUSHIELD_CHECK(confidence > 0.0 && confidence < 1.0 && dimension >= 1) << confidence << ", " << dimension;
  return gsl_cdf_chisq_Pinv(confidence, dimension);
}

FirstOrderPropagation PropagateFirstOrder(const std::vector<double>& gradient, const std::vector<double>& covariance) {
  const int n = static_cast<int>(gradient.size());
  const auto sigma = AsMatrix(covariance, n);
  const Eigen::Map<const Eigen::VectorXd> g(gradient.data(), n);
  const Eigen::VectorXd sigma_g = sigma * g;
  FirstOrderPropagation out;
  out.variance = g.dot(sigma_g);
  out.diagonal_share.resize(n);
  out.share.resize(n);
  for (int k = 0; k < n; ++k) {
    out.diagonal_share[k] = out.variance > 0.0 ? g[k] * g[k] * sigma(k, k) / out.variance : kNaN;
    out.share[k] = out.variance > 0.0 ? g[k] * sigma_g[k] / out.variance : kNaN;
  }
  return out;
}

double Quantile(const std::vector<double>& sorted, double probability) {
  if (sorted.empty()) return kNaN;
  const double h = (static_cast<double>(sorted.size()) - 1.0) * probability;
  const std::size_t lo = static_cast<std::size_t>(std::floor(h));
  const std::size_t hi = std::min(lo + 1, sorted.size() - 1);
  return sorted[lo] + (h - static_cast<double>(lo)) * (sorted[hi] - sorted[lo]);
}

SampleStatistics Statistics(std::vector<double> values) {
  values.erase(std::remove_if(values.begin(), values.end(), [](double v) { return !std::isfinite(v); }), values.end());
  SampleStatistics s;
  s.finite = static_cast<int>(values.size());
  if (values.size() < 2) {
    s.mean = s.std = s.p05 = s.p50 = s.p95 = kNaN;
    if (values.size() == 1) s.mean = s.p05 = s.p50 = s.p95 = values[0];
    return s;
  }
  const double n = static_cast<double>(values.size());
  s.mean = std::accumulate(values.begin(), values.end(), 0.0) / n;
  double squares = 0.0;
  for (double v : values) squares += (v - s.mean) * (v - s.mean);
  s.std = std::sqrt(squares / (n - 1.0));
  std::sort(values.begin(), values.end());
  s.p05 = Quantile(values, 0.05);
  s.p50 = Quantile(values, 0.50);
  s.p95 = Quantile(values, 0.95);
  return s;
}

std::vector<double> InformationMatrix(const std::vector<double>& jacobian, int dimension, double weight) {
  PNEUSHIELD_CHECK(dimension >= 1 && jacobian.size() % static_cast<std::size_t>(dimension) == 0)
      << jacobian.size() << " Jacobian entries for " << dimension << " columns";
  const Eigen::Index rows = static_cast<Eigen::Index>(jacobian.size() / static_cast<std::size_t>(dimension));
  const Eigen::Map<const Matrix> j(jacobian.data(), rows, dimension);
  const Matrix f = weight * (j.transpose() * j);
  return std::vector<double>(f.data(), f.data() + f.size());
}

TestDesignResult EvaluateTestInformation(const std::vector<double>& covariance, const std::vector<double>& information,
                                         const std::vector<std::vector<double>>& gradients) {
  const int n = DimensionOf(covariance);
  const auto sigma = AsMatrix(covariance, n);
  const auto delta = AsMatrix(information, n);
  // With Sigma = L L^T: det(posterior) = det(Sigma) / det(I + L^T dF L) and posterior =
  // L (I + L^T dF L)^-1 L^T, which never forms Sigma^-1 (entries of 1e9 for the prototype's fit).
  const Eigen::LLT<Matrix> llt(sigma);
  PNEUSHIELD_CHECK(llt.info() == Eigen::Success) << "the covariance is not positive definite";
  const Matrix l = llt.matrixL();
  Matrix inner = Matrix::Identity(n, n) + l.transpose() * delta * l;
  inner = 0.5 * (inner + inner.transpose());
  const Eigen::LLT<Matrix> inner_llt(inner);
  PNEUSHIELD_CHECK(inner_llt.info() == Eigen::Success) << "I + L^T dF L is not positive definite";
  const Matrix inner_l = inner_llt.matrixL();
  TestDesignResult out;
  out.log_det_reduction = 0.0;
  for (int k = 0; k < n; ++k) out.log_det_reduction += 2.0 * std::log(inner_l(k, k));
  const Matrix posterior = l * inner_llt.solve(l.transpose());
  out.posterior_covariance.assign(posterior.data(), posterior.data() + posterior.size());
  for (const auto& gradient : gradients) {
    PNEUSHIELD_CHECK(gradient.size() == static_cast<std::size_t>(n)) << gradient.size() << " gradient entries for " << n;
    const Eigen::Map<const Eigen::VectorXd> g(gradient.data(), n);
    out.predicted_std.push_back(std::sqrt(std::max(0.0, g.dot(posterior * g))));
  }
  return out;
}

std::vector<int> RankDescending(const std::vector<double>& scores) {
  std::vector<std::size_t> order(scores.size());
  std::iota(order.begin(), order.end(), std::size_t{0});
  std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
    const bool fa = std::isfinite(scores[a]), fb = std::isfinite(scores[b]);
    if (fa != fb) return fa;
    return fa && scores[a] > scores[b];
  });
  std::vector<int> rank(scores.size());
  for (std::size_t r = 0; r < order.size(); ++r) rank[order[r]] = static_cast<int>(r) + 1;
  return rank;
}

}  // namespace pneushield
