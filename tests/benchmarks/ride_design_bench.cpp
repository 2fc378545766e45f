// One ride-objective evaluation of experiments/design_for_ride.json (design.target.kind "ride"): the subunit's
// describing function, the joint's K' and pressure checks and the train's frequency domain on the search grid
// at every speed, for the damper-matching design (12 subunits). Each iteration uses a fresh evaluator, so
// nothing is cached between them. Five repetitions: read the median.
//
//   build/tests/benchmarks/ride_design_bench --benchmark_counters_tabular=true
#include <benchmark/benchmark.h>

#include <filesystem>

#include "app/ride_design.hpp"
#include "pneushield/config/experiment.hpp"
#include "pneushield/design/design_config.hpp"

namespace {

using namespace pneushield;

void BM_RideObjectiveEvaluation(benchmark::State& state) {
  const std::filesystem::path source(PNEUSHIELD_SOURCE_DIR);
  const ExperimentConfig config = LoadExperiment(source / "experiments/design_for_ride.json");
  const DesignConfig design = ParseDesignConfig(config, source);
  const ride_design::RideSetup setup = ride_design::MakeRideSetup(config, design);
  vehicle_job::FrequencyDomainSpec grid = setup.analysis.frequency_domain;
  grid.f_min_Hz = design.ride.search_grid.f_min_Hz;
  grid.f_max_Hz = design.ride.search_grid.f_max_Hz;
  grid.df_Hz = design.ride.search_grid.df_Hz;
  double objective = 0.0;
  for (auto _ : state) {
    const ride_design::RideEvaluator evaluator(setup, grid);
    objective = evaluator.Evaluate(setup.train.intercar.windshield).design.objective;
    benchmark::DoNotOptimize(objective);
  }
  state.counters["objective"] = objective;
  state.counters["frequencies"] = (grid.f_max_Hz - grid.f_min_Hz) / grid.df_Hz + 1;
}
BENCHMARK(BM_RideObjectiveEvaluation)->Unit(benchmark::kMillisecond)->Repetitions(5)->Iterations(3);

}  // namespace

BENCHMARK_MAIN();
