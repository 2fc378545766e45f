// Sperling, windowed ride and Welch against closed forms: the published check values of README "Ride indices of measured car-body accelerations",
// the classical single-sine form, the exact three-line periodogram of a Hann-windowed sine, Parseval.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "pneushield/vehicle/ride_index.hpp"

namespace pneushield::vehicle {
namespace {

// A single line of mean square a^2/2 at grid point k0 of f = k df: G = (a^2/2)/df there, 0 elsewhere.
Spectrum LineSpectrum(double peak, double f0, double df, double f_max) {
  Spectrum s;
  for (int k = 0; k * df <= f_max + 1e-12; ++k) {
    s.f_Hz.push_back(k * df);
    s.psd.push_back(std::abs(k * df - f0) < 0.5 * df ? 0.5 * peak * peak / df : 0.0);
  }
  return s;
}

std::vector<double> Sine(double peak, double f, double rate, double duration_s, double phase = 0.3, double offset = 0.0) {
  std::vector<double> x(static_cast<std::size_t>(std::lround(duration_s * rate)));
  for (std::size_t i = 0; i < x.size(); ++i) x[i] = offset + peak * std::sin(2 * M_PI * f * i / rate + phase);
  return x;
}

TEST(Sperling, PublishedCheckValuesOfAOneHertzVerticalSine) {
  // README "Ride indices of measured car-body accelerations": 1 m/s^2 at 1 Hz vertical gives 3.21 spectral, 3.19 classical (quoted to 2 decimals).
  const Spectrum line = LineSpectrum(1.0, 1.0, 0.01, 50.0);
  EXPECT_NEAR(SperlingFromPsd(line.f_Hz, line.psd, RideDirection::kVertical), 3.21, 0.005);
  EXPECT_NEAR(SperlingClassicalSine(1.0, 1.0, RideDirection::kVertical), 3.19, 0.005);
  // B_s(1) by hand: 0.588 sqrt((1.911 + 0.0625) / (0.7223^2 + 1.5262^2)) = 0.48920.
  EXPECT_NEAR(SperlingWeight(RideDirection::kVertical, 1.0), 0.48920, 5e-5);
  EXPECT_DOUBLE_EQ(SperlingWeight(RideDirection::kLateral, 3.0), 1.25 * SperlingWeight(RideDirection::kVertical, 3.0));
  EXPECT_TRUE(std::isnan(SperlingWeight(RideDirection::kLongitudinal, 1.0)));
}

TEST(Sperling, SpectralAgreesWithClassicalForSinesInBothDirections) {
  // B(f) is a smooth fit of the stepwise classical F(f): for sines in 0.7-15 Hz the two published forms
  // differ by up to 3.1 % of W (both scale as a^0.3). A lost factor (the 2 of the one-sided mean square,
  // the lateral 1.25) moves W by >= 7 %.
  constexpr double kFormsAgree = 0.035;
  for (const double peak : {0.3, 1.0, 2.0}) {
    for (const double f : {0.7, 1.0, 1.5, 2.0, 3.0, 4.0, 5.0, 8.0, 10.0}) {
      const Spectrum line = LineSpectrum(peak, f, 0.05, 50.0);
      EXPECT_NEAR(SperlingFromPsd(line.f_Hz, line.psd, RideDirection::kVertical),
                  SperlingClassicalSine(peak, f, RideDirection::kVertical),
                  kFormsAgree * SperlingClassicalSine(peak, f, RideDirection::kVertical))
          << "vertical " << peak << " m/s^2 at " << f << " Hz";
    }
    for (const double f : {0.7, 1.0, 1.5, 2.0, 3.0, 4.0, 6.0, 8.0, 10.0, 15.0}) {
      const Spectrum line = LineSpectrum(peak, f, 0.05, 50.0);
      EXPECT_NEAR(SperlingFromPsd(line.f_Hz, line.psd, RideDirection::kLateral),
                  SperlingClassicalSine(peak, f, RideDirection::kLateral),
                  kFormsAgree * SperlingClassicalSine(peak, f, RideDirection::kLateral))
          << "lateral " << peak << " m/s^2 at " << f << " Hz";
    }
  }
}

TEST(Sperling, IntegratesOnlyTheBandAndScalesAsThePowerOfTheIntegral) {
  // Lines outside 0.5-40 Hz contribute nothing.
  const Spectrum low = LineSpectrum(1.0, 0.3, 0.05, 50.0), high = LineSpectrum(1.0, 45.0, 0.05, 50.0);
  EXPECT_EQ(SperlingFromPsd(low.f_Hz, low.psd, RideDirection::kVertical), 0.0);
  EXPECT_EQ(SperlingFromPsd(high.f_Hz, high.psd, RideDirection::kVertical), 0.0);
  // A flat PSD G0 on a fine grid: W^6.67 = 2e4 G0 * integral of B^2 (the integral by Simpson on 0.5-40 Hz).
  Spectrum flat;
  for (int k = 0; k <= 50000; ++k) {
    flat.f_Hz.push_back(k * 0.001);
    flat.psd.push_back(0.01);
  }
  double simpson = 0.0;
  const int n = 7900;
  const double h = (40.0 - 0.5) / n;
  for (int i = 0; i <= n; ++i) {
    const double b = SperlingWeight(RideDirection::kVertical, 0.5 + i * h);
    simpson += (i == 0 || i == n ? 1 : (i % 2 ? 4 : 2)) * b * b;
  }
  simpson *= h / 3;
  // Trapezoid on 1 mHz against Simpson: relative difference ~1e-7 in the integral.
  EXPECT_NEAR(SperlingFromPsd(flat.f_Hz, flat.psd, RideDirection::kVertical),
              std::pow(2e4 * 0.01 * simpson, 1 / 6.67), 1e-6);
}

TEST(WindowedRide, SineEqualsItsAnalyticHannLineSpectrum) {
  // 2.4 Hz is grid line k0 = 12 of a 5-s window (df = 0.2 Hz). The periodic Hann window's DFT has three
  // lines (N/2 and -N/4 twice), so the normalised periodogram is exactly a^2/(3 df) at k0 and a^2/(12 df)
  // at k0 +- 1 (together a^2/2), zero elsewhere.
  const double rate = 200.0, df = 0.2, f0 = 2.4, a = 0.7;
  const std::vector<double> x = Sine(a, f0, rate, 21.3, 0.3, 0.05);  // 4 whole windows and a dropped tail
  Spectrum analytic;
  for (int k = 0; k <= 500; ++k) {
    analytic.f_Hz.push_back(k * df);
    analytic.psd.push_back(k == 12 ? a * a / (3 * df) : (k == 11 || k == 13) ? a * a / (12 * df) : 0.0);
  }
  for (RideDirection d : {RideDirection::kLateral, RideDirection::kVertical}) {
    const auto windows = WindowedRide(x, rate, d);
    ASSERT_EQ(windows.size(), 4u);
    const double expected = SperlingFromPsd(analytic.f_Hz, analytic.psd, d);
    for (std::size_t i = 0; i < windows.size(); ++i) {
      EXPECT_DOUBLE_EQ(windows[i].start_s, 5.0 * i);
      // Round-off of a 1000-point FFT: 1e-10 relative.
      EXPECT_NEAR(windows[i].sperling, expected, 1e-10 * expected);
      // 12 whole cycles per window: the mean-removed RMS is a / sqrt(2) (the offset removed).
      EXPECT_NEAR(windows[i].rms, a / std::sqrt(2.0), 1e-12);
    }
  }
  const auto longitudinal = WindowedRide(x, rate, RideDirection::kLongitudinal);
  ASSERT_EQ(longitudinal.size(), 4u);
  EXPECT_TRUE(std::isnan(longitudinal[0].sperling));
  EXPECT_NEAR(longitudinal[0].rms, a / std::sqrt(2.0), 1e-12);
  EXPECT_TRUE(WindowedRide(Sine(a, f0, rate, 4.9), rate, RideDirection::kVertical).empty());
}

TEST(Welch, ParsevalAndTheVarianceOfWhiteNoise) {
  std::mt19937_64 engine(7);
  std::normal_distribution<double> noise(0.0, 0.3);
  const double rate = 100.0;
  std::vector<double> x(1 << 15);
  for (double& v : x) v = 0.2 + noise(engine);
  const Spectrum s = Welch(x, rate, 10.0, 0.5);
  ASSERT_EQ(s.f_Hz.size(), 501u);
  const double df = s.f_Hz[1] - s.f_Hz[0];
  EXPECT_DOUBLE_EQ(df, 0.1);
  double integral = 0.0;
  for (double p : s.psd) integral += p * df;
  // Parseval per segment: the sum of the one-sided lines times df is the Hann-weighted mean square of the
  // mean-removed segment, sum w^2 (x - mean)^2 / sum w^2; averaged over the segments (round-off only).
  const std::size_t n = 1000, step = 500;
  double expected = 0.0;
  std::size_t segments = 0;
  for (std::size_t start = 0; start + n <= x.size(); start += step, ++segments) {
    double mean = 0, sw2 = 0, swx = 0;
    for (std::size_t i = 0; i < n; ++i) mean += x[start + i] / n;
    for (std::size_t i = 0; i < n; ++i) {
      const double w = 0.5 * (1 - std::cos(2 * M_PI * i / n));
      sw2 += w * w;
      swx += w * w * (x[start + i] - mean) * (x[start + i] - mean);
    }
    expected += swx / sw2;
  }
  expected /= segments;
  EXPECT_NEAR(integral, expected, 1e-12 * expected);
  // And that is the variance 0.09 within sampling error: ~1 % for 2^15 samples; 3 % is 3 sigma.
  EXPECT_NEAR(integral, 0.09, 0.03 * 0.09);
}

TEST(Welch, FindsASineAndItsMeanSquare) {
  const double rate = 256.0, f0 = 7.37, a = 1.5;
  const std::vector<double> x = Sine(a, f0, rate, 64.0, 1.1, -3.0);
  const Spectrum s = Welch(x, rate, 8.0, 0.5);
  std::size_t peak = 0;
  for (std::size_t k = 1; k < s.psd.size(); ++k)
    if (s.psd[k] > s.psd[peak]) peak = k;
  const double df = s.f_Hz[1];
  EXPECT_NEAR(s.f_Hz[peak], f0, 0.5 * df);
  double integral = 0.0;
  for (double p : s.psd) integral += p * df;
  // Off a grid line the Hann-weighted mean square of a sine differs from a^2/2 by the window's ripple
  // over 59 cycles per segment: well under 0.5 %.
  EXPECT_NEAR(integral, a * a / 2, 0.005 * a * a / 2);
}

}  // namespace
}  // namespace pneushield::vehicle

namespace pneushield::vehicle {
namespace {

TEST(MeanComfort, WeightingsAgainstIsoTablesAndDesign) {
  // ISO 2631-1 Table 3, Wd x 1000 at the third-octave centres: 0.1 Hz 62.4, 0.5 Hz 853, 1 Hz 1011, 2 Hz 890,
  // 4 Hz 512, 8 Hz 253, 16 Hz 125. The table is at nominal band frequencies (up to 1.2 % off the exact
  // ones) and rounded to 3 digits: 1.5 %.
  const std::vector<std::pair<double, double>> wd = {{0.1, 0.0624}, {0.5, 0.853}, {1.0, 1.011}, {2.0, 0.890},
                                                     {4.0, 0.512},  {8.0, 0.253}, {16.0, 0.125}};
  for (const auto& [f, value] : wd)
    EXPECT_NEAR(std::abs(ComfortWeightingResponse(ComfortWeighting::kWd, f)), value, 0.015 * value) << f;
  // Wb's gain K (f5/f6)^2 = 1.024 x 0.390625 = 0.4 is its low-frequency plateau; at 1 Hz the 0.4 Hz high
  // pass and the step's rise take 3.7 % off it.
  EXPECT_NEAR(std::abs(ComfortWeightingResponse(ComfortWeighting::kWb, 1.0)), 0.4, 0.04 * 0.4);
  EXPECT_EQ(ComfortWeightingFor(RideDirection::kVertical), ComfortWeighting::kWb);
  EXPECT_EQ(ComfortWeightingFor(RideDirection::kLateral), ComfortWeighting::kWd);
}

TEST(MeanComfort, WeightedRmsOfASineAndTheIndex) {
  // A sine passes the weighting scaled by |W(f0)|: interior 5-s windows have RMS a |W| / sqrt 2 (the
  // record's abrupt ends ring for ~1 s and touch the first and last window only).
  const double rate = 200.0, a = 0.8;
  for (const auto& [weighting, f0] : {std::pair{ComfortWeighting::kWd, 1.6}, std::pair{ComfortWeighting::kWb, 6.4}}) {
    std::vector<double> x(200 * 40);
    for (std::size_t i = 0; i < x.size(); ++i) x[i] = a * std::sin(2 * M_PI * f0 * i / rate);
    const std::vector<double> rms = WeightedWindowRms(x, rate, weighting);
    ASSERT_EQ(rms.size(), 8u);
    const double expected = a * std::abs(ComfortWeightingResponse(weighting, f0)) / std::sqrt(2.0);
    for (std::size_t w = 1; w + 1 < rms.size(); ++w) EXPECT_NEAR(rms[w], expected, 0.005 * expected) << w;
  }
  std::vector<double> v;
  for (int i = 21; i >= 1; --i) v.push_back(i);
  EXPECT_DOUBLE_EQ(Percentile(v, 95.0), 20.0);  // position 0.95 x 20 = 19 of the sorted values
  EXPECT_DOUBLE_EQ(Percentile(v, 97.5), 20.5);
  EXPECT_TRUE(std::isnan(Percentile({}, 95.0)));
  EXPECT_DOUBLE_EQ(MeanComfortNmv(0.1, 0.2, 0.2), 1.8);  // 6 sqrt(0.09)
}

}  // namespace
}  // namespace pneushield::vehicle
