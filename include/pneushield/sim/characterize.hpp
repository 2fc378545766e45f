#pragma once
// Dynamic characteristics over a (frequency x amplitude) grid: one periodic steady-state loop per
// condition. Each amplitude is a frequency sweep in ascending order, every loop warm-started from its
// neighbour (frequency continuation); the first frequency of each amplitude is continued across
// amplitudes. Amplitude chains run in parallel; the chain structure never depends on the thread
// count, so results are bit-identical whatever --threads is.
#include <functional>
#include <vector>

#include "pneushield/core/parallel_for.hpp"  // ParallelFor, which the sweeps run on
#include "pneushield/sim/device.hpp"

namespace pneushield {

struct ConditionResult {
  double frequency_Hz = 0.0;
  double amplitude = 0.0;
  LoopResponse response;
};

struct CharacterizationOptions {
  SolverOptions solver;
  int threads = 1;
  bool keep_loops = false;  // otherwise loop samples are dropped after the metrics are taken
  // Without keep_loops, the conditions (amplitude-major index) whose samples are kept all the same:
  // the few loops a plot draws.
  std::vector<bool> keep_loop;
  // Predict each orbit from the previous orbits and their slopes d z/d ln(f) (cubic Hermite; one
  // more sensitivity column per period): 1.1 instead of 1.6 periods per loop on the benchmark grid.
  // Cheap with the explicit integrator (a column is two more components of one system); with BDF
  // each period costs ~30 % more.
  bool frequency_slope = true;
};

struct CharacterizationResult {
  std::vector<ConditionResult> conditions;  // amplitude-major, frequencies ascending within each
  int failures = 0;
  long periods_integrated = 0;
  double mean_periods_per_loop() const {
    return conditions.empty() ? 0.0 : static_cast<double>(periods_integrated) / conditions.size();
  }
};

// progress(done) is called from worker threads after each finished condition (may be empty).
CharacterizationResult Characterize(const Device& device, std::vector<double> frequencies_Hz,
                                    std::vector<double> amplitudes, const CharacterizationOptions& options,
                                    const std::function<void()>& progress = {});

}  // namespace pneushield
