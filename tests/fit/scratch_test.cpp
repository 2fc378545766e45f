#include <gtest/gtest.h>
#include <chrono>
#include <cstdio>
#include "fit_test_support.hpp"
#include "pneushield/fit/fitter.hpp"
using namespace pneushield;
TEST(Scratch, Pipeline) {
  FitModel truth; truth.windshield.subunit.discharge_coefficient=0.62; truth.windshield.subunit.polytropic_exponent=1.25; truth.windshield.subunit.effective_area_slope_m=0.5;
  double fs[] = {0.5,1.5,3,6}; double xs[]={1e-3,3e-3,2e-3,0.5e-3};
  for (double settle : {0.0, 20.0, 40.0}) for (double cycles : {10.0}) for (double noise : {0.0}) for (double drift : {2.0}) {
  std::vector<FitCondition> cs;
  PreprocessOptions pre; pre.phase_bins = 128;
  for (int i=0;i<4;++i) {
    auto m = fit_test::NoisyRecord(fit_test::CleanRecord(truth, fs[i], xs[i], cycles, 1000, settle), noise, drift, 7+i, "c"+std::to_string(i));
    auto loop = PreprocessMeasurement(m, pre);
    printf("  %g Hz: dropped %d used %d, noise %g, bin noise %g, f %.8g X %.8g\n", fs[i], loop.cycles_dropped, loop.cycles_used, loop.force_noise_N, loop.force_noise_per_bin_N[0], loop.frequency_Hz, loop.amplitude_m);
    cs.push_back(MakeFitCondition(loop, FitWeights::kUniform));
  }
  FitModel base;
  std::vector<FreeParameter> free = {{"discharge_coefficient", 0.43, 0.2, 1.0, true},{"polytropic_exponent", 1.63, 1.0, 1.67, true},{"effective_area_slope_m", 0.2, -2.0, 2.0, false}};
  FitOptions o; o.residuals.solver.samples_per_period=128;
  auto r = FitParameters(base, free, cs, o);
  printf("settle %g cycles %g noise %g drift %g\n%s", settle, cycles, noise, drift, r.BriefReport().c_str());
  for (auto& c : r.conditions) printf("  %s rms %g r2 %.8f\n", c.label.c_str(), c.rms_residual_N, c.r_squared);
  printf("  s2 %g\n", r.residual_variance);
  }
}
