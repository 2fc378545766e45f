// Model-core speed: one loop (1 Hz, 1 mm, default tolerances) by shooting and by cycling, and the
// full subunit_characteristics grid (30 frequencies x 4 amplitudes) on 1 and 2 threads.
#include <benchmark/benchmark.h>

#include <cmath>

#include "pneushield/config/experiment.hpp"
#include "pneushield/sim/characterize.hpp"

namespace pneushield {
namespace {

void OneLoop(benchmark::State& state, PssMethod method) {
  const Device device(WindshieldParams{}, ExcitationMode::kLongitudinal);
  SolverOptions options;
  options.method = method;
  int periods = 0;
  for (auto _ : state) {
    const LoopResponse r = device.RespondSinusoid(1.0, 1e-3, options);
    benchmark::DoNotOptimize(r.metrics.k_storage);
    periods = r.periods_integrated;
  }
  state.counters["periods_per_loop"] = periods;
}

void BM_LoopShooting(benchmark::State& state) { OneLoop(state, PssMethod::kShooting); }
void BM_LoopCycling(benchmark::State& state) { OneLoop(state, PssMethod::kCycling); }

void BM_SubunitCharacteristicsGrid(benchmark::State& state) {
  const ExperimentConfig config =
      LoadExperiment(std::string(PNEUSHIELD_SOURCE_DIR) + "/experiments/subunit_characteristics.json");
  const Device device = config.MakeDevice();
  CharacterizationOptions options;
  options.solver = config.solver;
  options.threads = static_cast<int>(state.range(0));
  double mean_periods = 0;
  std::size_t loops = 0;
  for (auto _ : state) {
    const auto r = Characterize(device, config.excitation.frequencies_Hz, config.excitation.amplitudes, options);
    mean_periods = r.mean_periods_per_loop();
    loops = r.conditions.size();
  }
  state.counters["loops"] = static_cast<double>(loops);
  state.counters["periods_per_loop"] = mean_periods;
  state.counters["loops_per_s"] = benchmark::Counter(static_cast<double>(loops) * state.iterations(), benchmark::Counter::kIsRate);
}

BENCHMARK(BM_LoopShooting)->Unit(benchmark::kMillisecond)->Repetitions(5)->ReportAggregatesOnly(true);
BENCHMARK(BM_LoopCycling)->Unit(benchmark::kMillisecond)->Repetitions(5)->ReportAggregatesOnly(true);
BENCHMARK(BM_SubunitCharacteristicsGrid)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime()
    ->Repetitions(5)->ReportAggregatesOnly(true);

}  // namespace
}  // namespace pneushield

BENCHMARK_MAIN();
