// Uncertainty propagation (fit/uncertainty.hpp): the Latin hypercube's strata and covariance, the
// first-order variance on a linear function (exact), sampled against first-order propagation through
// the windshield model over a covariance small enough to be linear, and the D-optimal choice of a rig
// test on a case whose answer is known.
#include "pneushield/fit/uncertainty.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <set>

#include "pneushield/fit/fit_problem.hpp"
#include "pneushield/sim/characterize.hpp"

namespace pneushield {
namespace {

// The covariance of the prototype fit's coordinates (ln Cd, slope/2, ln n): fit_subunit_prototype's fit.json.
const std::vector<double> kPrototypeCovariance = {5.36764129561403e-09,  2.157155569300236e-09,  -1.2798590143018629e-09,
                                                  2.157155569300236e-09, 2.0054521441846744e-09, -1.6179854016870238e-09,
                                                  -1.2798590143018629e-09, -1.6179854016870238e-09, 2.5838700206657354e-09};

double NormalCdf(double z) { return 0.5 * std::erfc(-z / std::sqrt(2.0)); }

TEST(LatinHypercubeNormal, EveryMarginHasOneSamplePerStratum) {
  const int n = 97, dimension = 4;
  const auto z = LatinHypercubeNormal(dimension, n, 7);
  ASSERT_EQ(z.size(), static_cast<std::size_t>(n));
  for (int d = 0; d < dimension; ++d) {
    std::set<int> strata;
    for (const auto& point : z) strata.insert(static_cast<int>(std::floor(NormalCdf(point[d]) * n)));
    EXPECT_EQ(strata.size(), static_cast<std::size_t>(n)) << "coordinate " << d;
    EXPECT_EQ(*strata.begin(), 0);
    EXPECT_EQ(*strata.rbegin(), n - 1);
  }
}

TEST(LatinHypercubeNormal, SampleCovarianceApproachesSigma) {
  // A correlated 3 x 3 covariance (the prototype's, scaled to order 1: the factor does not matter).
  std::vector<double> sigma = kPrototypeCovariance;
  for (double& v : sigma) v *= 1e9;
  const int n = 2000;
  const std::vector<double> mean = {1.0, -2.0, 0.5};
  const auto x = CorrelatedSamples(mean, CholeskyFactor(sigma, 3), LatinHypercubeNormal(3, n, 3));
  std::vector<double> m(3, 0.0), c(9, 0.0);
  for (const auto& p : x)
    for (int a = 0; a < 3; ++a) m[a] += p[a] / n;
  for (const auto& p : x)
    for (int a = 0; a < 3; ++a)
      for (int b = 0; b < 3; ++b) c[a * 3 + b] += (p[a] - m[a]) * (p[b] - m[b]) / (n - 1);
  for (int a = 0; a < 3; ++a) {
    // The LHS fixes each margin's strata, so the means are far better than sigma/sqrt(n); 4 standard
    // errors of a plain random sample bound both.
    EXPECT_NEAR(m[a], mean[a], 4.0 * std::sqrt(sigma[a * 3 + a] / n)) << a;
    for (int b = 0; b < 3; ++b) {
      // Standard error of a sample covariance of a normal pair: sqrt((s_aa s_bb + s_ab^2) / n).
      const double se = std::sqrt((sigma[a * 3 + a] * sigma[b * 3 + b] + sigma[a * 3 + b] * sigma[a * 3 + b]) / n);
      EXPECT_NEAR(c[a * 3 + b], sigma[a * 3 + b], 4.0 * se) << a << ", " << b;
    }
  }
}

TEST(PropagateFirstOrder, LinearFunctionHasTheExactVarianceAndShares) {
  // y = 3 x0 - 2 x1 + 0.5 x2: var y = g^T Sigma g exactly, and its correlated shares sum to 1.
  const std::vector<double> sigma = {4.0, 1.0, 0.0, 1.0, 2.0, -0.5, 0.0, -0.5, 1.0};
  const std::vector<double> g = {3.0, -2.0, 0.5};
  const auto p = PropagateFirstOrder(g, sigma);
  // 9*4 + 4*2 + 0.25*1 + 2*(3*-2*1) + 2*(-2*0.5*-0.5) = 36 + 8 + 0.25 - 12 + 1 = 33.25
  EXPECT_DOUBLE_EQ(p.variance, 33.25);
  EXPECT_DOUBLE_EQ(p.diagonal_share[0], 36.0 / 33.25);
  EXPECT_DOUBLE_EQ(p.diagonal_share[1], 8.0 / 33.25);
  EXPECT_NEAR(p.share[0] + p.share[1] + p.share[2], 1.0, 1e-15);
  EXPECT_DOUBLE_EQ(p.share[0], 3.0 * (3.0 * 4.0 - 2.0 * 1.0) / 33.25);

  // The samples of the same linear function: its sample std converges to sqrt(33.25); with 4000 LHS
  // points the relative error of a std is about 1/sqrt(2n) = 1.1 %, so 5 % is 4.5 standard errors.
  const auto x = CorrelatedSamples({0.0, 0.0, 0.0}, CholeskyFactor(sigma, 3), LatinHypercubeNormal(3, 4000, 11));
  std::vector<double> y;
  for (const auto& p3 : x) y.push_back(3 * p3[0] - 2 * p3[1] + 0.5 * p3[2]);
  const SampleStatistics s = Statistics(y);
  EXPECT_NEAR(s.std, std::sqrt(33.25), 0.05 * std::sqrt(33.25));
  EXPECT_NEAR(s.mean, 0.0, 4.0 * std::sqrt(33.25 / 4000));
  // Quantiles of a normal: p95 - p05 = 2 * 1.645 sigma, within the same 5 %.
  EXPECT_NEAR(s.p95 - s.p05, 2 * 1.6449 * std::sqrt(33.25), 0.05 * 2 * 1.6449 * std::sqrt(33.25));
}

TEST(Statistics, QuantilesInterpolateBetweenOrderStatistics) {
  const SampleStatistics s = Statistics({4.0, 1.0, 3.0, 2.0, NAN, 5.0});
  EXPECT_EQ(s.finite, 5);
  EXPECT_DOUBLE_EQ(s.mean, 3.0);
  EXPECT_DOUBLE_EQ(s.std, std::sqrt(2.5));
  EXPECT_DOUBLE_EQ(s.p50, 3.0);
  EXPECT_DOUBLE_EQ(s.p05, 1.2);  // h = 4 * 0.05 = 0.2 between 1 and 2
  EXPECT_DOUBLE_EQ(s.p95, 4.8);
}

TEST(EvaluateTestInformation, PicksTheTestInformativeAboutTheParameterThatDrivesTheOutput) {
  // Two independent parameters with std 1; the output depends on parameter 0 only. Test A measures
  // parameter 0 with noise 0.5 (information 4), test B parameter 1 with noise 0.25 (information 16):
  // B shrinks the covariance's volume more (D-optimal), A is the one that shrinks the output's std.
  const std::vector<double> sigma = {1.0, 0.0, 0.0, 1.0};
  const std::vector<std::vector<double>> g = {{1.0, 0.0}};
  const auto a = EvaluateTestInformation(sigma, InformationMatrix({1.0, 0.0}, 2, 1.0 / 0.25), g);
  const auto b = EvaluateTestInformation(sigma, InformationMatrix({0.0, 1.0}, 2, 1.0 / 0.0625), g);
  // Closed forms: posterior variance 1/(1 + F), log det reduction ln(1 + F).
  EXPECT_NEAR(a.log_det_reduction, std::log(5.0), 1e-14);
  EXPECT_NEAR(b.log_det_reduction, std::log(17.0), 1e-14);
  EXPECT_NEAR(a.predicted_std[0], std::sqrt(1.0 / 5.0), 1e-15);
  EXPECT_NEAR(b.predicted_std[0], 1.0, 1e-15);
  EXPECT_EQ(RankDescending({a.log_det_reduction, b.log_det_reduction}), (std::vector<int>{2, 1}));

  // With equal information, the test of the output's parameter wins on both counts; a correlated
  // prior: the posterior is (Sigma^-1 + F)^-1, checked against the 2 x 2 inverse by hand.
  const std::vector<double> correlated = {2.0, 0.6, 0.6, 1.0};
  const auto c = EvaluateTestInformation(correlated, InformationMatrix({1.0, 0.0, 0.0, 1.0}, 2, 3.0), g);
  // Sigma^-1 = [1, -0.6; -0.6, 2] / 1.64; + 3 I; invert.
  const double i00 = 1.0 / 1.64 + 3.0, i01 = -0.6 / 1.64, i11 = 2.0 / 1.64 + 3.0;
  const double det = i00 * i11 - i01 * i01;
  EXPECT_NEAR(c.posterior_covariance[0], i11 / det, 1e-14);
  EXPECT_NEAR(c.posterior_covariance[1], -i01 / det, 1e-14);
  EXPECT_NEAR(c.log_det_reduction, std::log(1.64) + std::log(det), 1e-13);
  EXPECT_NEAR(c.predicted_std[0], std::sqrt(i11 / det), 1e-14);
  EXPECT_EQ(RankDescending({NAN, 1.0, 3.0, 1.0}), (std::vector<int>{4, 2, 1, 3}));
}

// Sampled against first-order propagation through the model itself: K' and C_eq of one subunit at
// 2 Hz, 2 mm over the prototype fit's covariance (standard errors of 1e-4 relative and less: the
// model is linear over it). 256 LHS samples; the sampled std of a linear output has a relative error
// of about 1/sqrt(2 * 256) = 4.4 % for a plain random sample (the LHS does better), so 10 % is over
// two standard errors of the worst case; the means agree to a tenth of the std.
TEST(UncertaintyPropagation, SampledAndFirstOrderAgreeOverTheFitsCovariance) {
  std::vector<FreeParameter> free = {{"discharge_coefficient", 0.65, 0.3, 1.0, true},
                                     {"effective_area_slope_m", 0.0, -2.0, 2.0, false},
                                     {"polytropic_exponent", 1.4, 1.0, 1.67, true}};
  const std::vector<double> estimate = {0.6199612956478159, 0.2999843916255496, 1.2995111193220772};
  const int np = 3;
  std::vector<double> mean(np);
  for (int k = 0; k < np; ++k) mean[k] = free[k].ToFitted(estimate[k]);
  FitModel base;
  base.windshield.subunit_count = 1;
  base.windshield.subunit.main_volume_m3 = 0.00044;
  base.windshield.subunit.aux_volume_m3 = 0.0044;
  base.windshield.subunit.orifice_diameter_m = 0.0015;
  SolverOptions solver;
  solver.rtol = 1e-9;  // the loop's noise stays far below the 1e-5 relative spread of the outputs
  solver.pss_tolerance = 1e-9;
  solver.samples_per_period = 256;
  auto outputs = [&](const std::vector<double>& u) {
    std::vector<double> values(np);
    for (int k = 0; k < np; ++k) values[k] = free[k].FromFitted(u[k]);
    const Device device(WithValues(base, free, values).windshield, ExcitationMode::kLongitudinal);
    CharacterizationOptions options;
    options.solver = solver;
    const auto r = Characterize(device, {2.0}, {0.002}, options);
    EXPECT_TRUE(r.conditions[0].response.ok());
    return std::vector<double>{r.conditions[0].response.metrics.k_storage, r.conditions[0].response.metrics.c_eq};
  };
  const std::vector<double> nominal = outputs(mean);
  std::vector<std::vector<double>> gradient(2, std::vector<double>(np));
  for (int k = 0; k < np; ++k) {
    const double h = std::sqrt(kPrototypeCovariance[k * np + k]);
    std::vector<double> up = mean, down = mean;
    up[k] += h;
    down[k] -= h;
    const auto yu = outputs(up), yd = outputs(down);
    for (int o = 0; o < 2; ++o) gradient[o][k] = (yu[o] - yd[o]) / (2 * h);
  }
  const int n = 256;
  const auto samples = CorrelatedSamples(mean, CholeskyFactor(kPrototypeCovariance, np), LatinHypercubeNormal(np, n, 1));
  std::vector<std::vector<double>> values(2);
  for (const auto& u : samples) {
    const auto y = outputs(u);
    for (int o = 0; o < 2; ++o) values[o].push_back(y[o]);
  }
  for (int o = 0; o < 2; ++o) {
    const double first_order_std = std::sqrt(PropagateFirstOrder(gradient[o], kPrototypeCovariance).variance);
    const SampleStatistics s = Statistics(values[o]);
    ASSERT_GT(first_order_std, 1e-7 * std::fabs(nominal[o])) << o;  // a spread well above the solver's noise
    EXPECT_NEAR(s.std, first_order_std, 0.10 * first_order_std) << "output " << o;
    EXPECT_NEAR(s.mean, nominal[o], 0.1 * first_order_std) << "output " << o;
  }
}

}  // namespace
}  // namespace pneushield
