#include "pneushield/design/objective.hpp"

#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <complex>
#include <iostream>

#include "pneushield/core/error.hpp"
#include "pneushield/design/target.hpp"

namespace pneushield {
namespace {

TEST(DesignEvaluatorScratch, Timing) {
  WindshieldParams w;
  w.subunit_count = 5;
  DesignProblem p;
  p.amplitudes_m = {0.001};
  p.frequencies_Hz = LogSpacedFrequencies(0.5, 3.0, 8);
  p.target_k_storage_N_per_m.assign(8, 5e6);
  p.target_c_eq_Ns_per_m.assign(8, 1e5);
  for (int spp : {2048, 256, 128, 64}) {
    p.solver.samples_per_period = spp;
    DesignEvaluator ev(p);
    auto t0 = std::chrono::steady_clock::now();
    DesignEvaluation e = ev.Evaluate(w);
    double dt = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    std::cout.precision(15);
    std::cout << spp << " J=" << e.objective << " t=" << dt << " periods=" << e.periods_integrated
              << " k0=" << e.k_storage_N_per_m[0] << " c0=" << e.c_eq_Ns_per_m[0] << " r=" << e.constraints.min_pressure_ratio
              << " swing=" << e.constraints.max_pressure_swing_Pa << "\n";
  }
  for (double rtol : {1e-6, 1e-7, 1e-8}) {
    p.solver.samples_per_period = 256;
    p.solver.rtol = rtol;
    DesignEvaluator ev(p);
    auto t0 = std::chrono::steady_clock::now();
    DesignEvaluation e = ev.Evaluate(w);
    double dt = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    std::cout << "rtol " << rtol << " J=" << e.objective << " t=" << dt << " periods=" << e.periods_integrated << " k0=" << e.k_storage_N_per_m[0] << "\n";
  }
}

}  // namespace
}  // namespace pneushield
