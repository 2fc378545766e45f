#pragma once
// Propagating a fit's uncertainty (docs/guide/uncertainty.md): Gaussian samples of the fitted
// coordinates (a Latin hypercube mapped through the inverse normal CDF and the covariance's Cholesky
// factor), first-order propagation var = g^T Sigma g with the per-parameter variance shares, sample
// statistics, and the D-optimal choice of one more rig test. Pure linear algebra: the models that turn
// coordinates into outputs are the caller's (src/app/uncertainty_job.cpp).
//
// Matrices are row-major std::vector<double> of P x P, coordinates as FreeParameter::ToFitted gives them.
#include <cstdint>
#include <string>
#include <vector>

namespace pneushield {

// Standard-normal Latin hypercube: count points of `dimension` coordinates; in every coordinate each of
// the `count` equal-probability strata of N(0, 1) holds exactly one point (the explore module's
// Latin hypercube, seeded the same way, through gsl_cdf_ugaussian_Pinv).
std::vector<std::vector<double>> LatinHypercubeNormal(int dimension, int count, std::uint64_t seed);

// Lower Cholesky factor L of a symmetric positive definite matrix (Sigma = L L^T); empty when it is not
// positive definite.
std::vector<double> CholeskyFactor(const std::vector<double>& covariance, int dimension);

// x_i = mean + L z_i for every standard-normal point z_i.
std::vector<std::vector<double>> CorrelatedSamples(const std::vector<double>& mean, const std::vector<double>& cholesky,
                                                   const std::vector<std::vector<double>>& standard_normal);

// Squared radius of the `confidence` ellipsoid of a `dimension`-variate normal: z^T z <= r^2
// (the chi-square quantile, gsl_cdf_chisq_Pinv).
double ConfidenceRadiusSquared(double confidence, int dimension);

// First-order propagation of Sigma through an output with gradient g (per fitted coordinate).
struct FirstOrderPropagation {
  double variance = 0.0;  // g^T Sigma g
  // Per coordinate: g_k^2 Sigma_kk / variance (uncorrelated share) and g_k (Sigma g)_k / variance
  // (with the correlations; these sum to 1, and may be negative).
  std::vector<double> diagonal_share, share;
};
FirstOrderPropagation PropagateFirstOrder(const std::vector<double>& gradient, const std::vector<double>& covariance);

// Mean, standard deviation (n - 1) and the 5/50/95 % quantiles (linear between order statistics,
// Hyndman-Fan type 7) of the finite values; NaN where fewer than two are finite.
struct SampleStatistics {
  double mean = 0.0, std = 0.0, p05 = 0.0, p50 = 0.0, p95 = 0.0;
  int finite = 0;
};
SampleStatistics Statistics(std::vector<double> values);
double Quantile(const std::vector<double>& sorted, double probability);

// What one candidate test adds: information delta_F = J^T J (J its weighted residual Jacobian with
// respect to the fitted coordinates, already divided by the noise), the posterior covariance
// (Sigma^-1 + delta_F)^-1, the D-optimal criterion ln det Sigma - ln det posterior (>= 0), and the
// posterior standard deviation of each key output (gradient).
struct TestDesignResult {
  double log_det_reduction = 0.0;
  std::vector<double> posterior_covariance;
  std::vector<double> predicted_std;  // one per gradient
};
TestDesignResult EvaluateTestInformation(const std::vector<double>& covariance, const std::vector<double>& information,
                                         const std::vector<std::vector<double>>& gradients);
// J^T J of a row-major rows x dimension Jacobian, times `weight`.
std::vector<double> InformationMatrix(const std::vector<double>& jacobian, int dimension, double weight = 1.0);

// Ranks (1 = best) by descending score; NaN scores rank last, ties keep the input order.
std::vector<int> RankDescending(const std::vector<double>& scores);

}  // namespace pneushield
