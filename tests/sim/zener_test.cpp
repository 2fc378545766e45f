// The exact small-amplitude result (a standard linear solid): while |pa - pb| stays inside the
// laminar band the nonlinear subunit is linear with q = G0*(pa - pb), and
//   K*(w) = K_lo + (K_hi - K_lo) * i w tau / (1 + i w tau),
//   K_hi = n P0 Ae0^2/Va0 + (P0 - Patm) a,  K_lo = n P0 Ae0^2/(Va0 + Vb) + (P0 - Patm) a,
//   tau = Va0 Vb / (G0 n R T0 (Va0 + Vb)),  G0 = Cd A Psi(r_lam) / (sqrt(R T0) (1 - r_lam)).
// With refill: K*(w) = rho0 Ae0^2 i w / (i w Ca + i w Cb/(1 + i w Cb/G0) + 1/Rs) + (P0 - Patm) a.
// Everything here is written out independently of the library's model code.
#include <gtest/gtest.h>

#include <cmath>
#include <complex>

#include "pneushield/sim/characterize.hpp"

namespace pneushield {
namespace {

using Complex = std::complex<double>;
constexpr double kR = 287.05;
constexpr double kK = 1.4;
// The stroke is 1 um: pressure swings of ~50 Pa stay far inside the laminar band (~600 Pa) and the
// gas-spring nonlinearity (Ae0*X/Va0 ~ 6e-5) enters the first harmonic only at second order.
constexpr double kStroke_m = 1e-6;
// Issue requirement is 1e-4; the default solver settings (stated accuracy 1e-5) do better.
constexpr double kRelativeTolerance = 2e-5;

double PsiSubsonic(double r) {
  return std::sqrt(2 * kK / (kK - 1) * (std::pow(r, 2 / kK) - std::pow(r, (kK + 1) / kK)));
}

Complex ZenerModulus(const SubunitParams& p, const Ambient& amb, double omega) {
  const double p0 = amb.pressure_Pa + p.charge_gauge_pressure_Pa;
  const double t0 = amb.temperature_K;
  const double n = p.polytropic_exponent;
  const double area = M_PI / 4 * p.orifice_diameter_m * p.orifice_diameter_m;
  const double g0 = p.discharge_coefficient * area * PsiSubsonic(p.laminar_pressure_ratio) /
                    (std::sqrt(kR * t0) * (1 - p.laminar_pressure_ratio));
  const double ae = p.effective_area_m2, va = p.main_volume_m3, vb = p.aux_volume_m3;
  const double preload_slope = (p0 - amb.pressure_Pa) * p.effective_area_slope_m;
  const Complex iw(0.0, omega);
  if (p.refill_time_constant_s > 0) {
    const double ca = va / (n * kR * t0), cb = vb / (n * kR * t0);
    const double rs = p.refill_time_constant_s / (ca + cb);
    const double rho0 = p0 / (kR * t0);
    return rho0 * ae * ae * iw / (iw * ca + iw * cb / (1.0 + iw * cb / g0) + 1.0 / rs) + preload_slope;
  }
  const double k_hi = n * p0 * ae * ae / va + preload_slope;
  const double k_lo = n * p0 * ae * ae / (va + vb) + preload_slope;
  const double tau = va * vb / (g0 * n * kR * t0 * (va + vb));
  return k_lo + (k_hi - k_lo) * iw * tau / (1.0 + iw * tau);
}

std::vector<double> Frequencies() {
  std::vector<double> f;
  for (int i = 0; i <= 16; ++i) f.push_back(0.05 * std::pow(400.0, i / 16.0));  // 0.05 ... 20 Hz
  return f;
}

void ExpectZener(const WindshieldParams& w, ExcitationMode mode, double amplitude, double modulus_factor) {
  const Device device(w, mode);
  CharacterizationOptions options;
  const auto result = Characterize(device, Frequencies(), {amplitude}, options);
  ASSERT_EQ(result.failures, 0);
  for (const auto& c : result.conditions) {
    const double omega = 2 * M_PI * c.frequency_Hz;
    const Complex k = modulus_factor * ZenerModulus(w.subunit, w.ambient, omega);
    const auto& m = c.response.metrics;
    EXPECT_NEAR(m.k_storage, k.real(), kRelativeTolerance * std::abs(k)) << c.frequency_Hz << " Hz";
    EXPECT_NEAR(m.c_eq, k.imag() / omega, kRelativeTolerance * std::abs(k) / omega) << c.frequency_Hz << " Hz";
    EXPECT_NEAR(m.k_loss, k.imag(), kRelativeTolerance * std::abs(k)) << c.frequency_Hz << " Hz";
  }
}

struct Case {
  const char* name;
  double slope_m;
  double refill_s;
};

class ZenerOracle : public ::testing::TestWithParam<Case> {};

TEST_P(ZenerOracle, OneSubunitMatchesClosedForm) {
  WindshieldParams w;
  w.subunit.effective_area_slope_m = GetParam().slope_m;
  w.subunit.refill_time_constant_s = GetParam().refill_s;
  ExpectZener(w, ExcitationMode::kLongitudinal, kStroke_m, 1.0);
}

TEST_P(ZenerOracle, FiveSubunitsLongitudinalAddUp) {
  WindshieldParams w;
  w.subunit_count = 5;
  w.subunit.effective_area_slope_m = GetParam().slope_m;
  w.subunit.refill_time_constant_s = GetParam().refill_s;
  ExpectZener(w, ExcitationMode::kLongitudinal, kStroke_m, 5.0);
}

TEST_P(ZenerOracle, YawRotationalStiffnessIsSumOfKyy) {
  // Asymmetric layout: a +-0.3 m pair, a +-0.6 m pair and one subunit at 0.9 m alone.
  WindshieldParams w;
  w.subunit_count = 5;
  w.subunit_lateral_positions_m = {-0.6, -0.3, 0.3, 0.6, 0.9};
  w.subunit.effective_area_slope_m = GetParam().slope_m;
  w.subunit.refill_time_constant_s = GetParam().refill_s;
  double sum_y2 = 0;
  for (double y : w.subunit_lateral_positions_m) sum_y2 += y * y;
  ExpectZener(w, ExcitationMode::kYaw, kStroke_m / 0.9, sum_y2);
}

INSTANTIATE_TEST_SUITE_P(Variants, ZenerOracle,
                         ::testing::Values(Case{"sealed", 0.0, 0.0}, Case{"slope", 0.6, 0.0},
                                           Case{"refill", 0.0, 20.0}, Case{"slope_refill", -0.4, 20.0}),
                         [](const auto& info) { return std::string(info.param.name); });

}  // namespace
}  // namespace pneushield
