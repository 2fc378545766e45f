#include <gtest/gtest.h>
#include <chrono>
#include <cstdio>
#include "fit_test_support.hpp"
#include "pneushield/fit/fitter.hpp"
using namespace pneushield;
TEST(Scratch, Failing) {
  FitModel truth;
  std::vector<FitCondition> conditions;
  conditions.push_back(fit_test::SimulatedCondition(truth, 1.0, 3e-3, 0.0, 64, 20.0, 3));
  conditions.push_back(fit_test::SimulatedCondition(truth, 4.0, 1e-3, 0.5, 64, 20.0, 3));
  std::vector<FreeParameter> free = {{"main_volume_m3", 2e-3, 1e-6, 1e-2, true}, {"charge_gauge_pressure_Pa", 0.0, -0.99e5, 1.0e6, false}};
  auto pts = MultistartPoints(free, 6, 3);
  ResidualOptions ro; ro.solver.samples_per_period = 64;
  for (auto& p : pts) {
    for (auto& c : conditions) {
      auto t0 = std::chrono::steady_clock::now();
      auto e = EvaluateConditionResiduals(truth, free, c, p, ro, true);
      printf("va0 %g pg %g: ok %d periods %d  %.3f s  %s\n", p[0], p[1], e.ok, e.periods_integrated, std::chrono::duration<double>(std::chrono::steady_clock::now()-t0).count(), e.message.c_str());
    }
  }
}
