// The replace-the-damper design search (experiments/design_replace_intercar_damper.json) for subunit
// counts 1-10 on 1 and 2 threads: wall time, evaluations and the objective reached. Counts are
// independent optimisations, so the second thread should give close to 2x (the ten counts cost
// about the same; the speed-up is bounded by the longest count left for the last thread).
//
//   build/tests/benchmarks/design_bench --benchmark_counters_tabular=true
// PNEUSHIELD_DESIGN_BENCH_CONFIG=FILE benchmarks another design experiment instead (its relative
// paths still resolve against the repository).
#include <benchmark/benchmark.h>
#include <sys/resource.h>

#include <cstdlib>
#include <filesystem>
#include <iostream>

#include "pneushield/config/experiment.hpp"
#include "pneushield/design/design_config.hpp"
#include "pneushield/design/design_search.hpp"
#include "pneushield/design/objective.hpp"
#include "pneushield/design/target.hpp"

namespace {

using namespace pneushield;

double ProcessCpuSeconds() {
  rusage usage{};
  getrusage(RUSAGE_SELF, &usage);
  return usage.ru_utime.tv_sec + usage.ru_stime.tv_sec + 1e-6 * (usage.ru_utime.tv_usec + usage.ru_stime.tv_usec);
}

struct Prepared {
  DesignConfig design;
  DesignProblem problem;
};

const Prepared& Experiment() {
  static const Prepared prepared = [] {
    const std::filesystem::path source(PNEUSHIELD_SOURCE_DIR);
    const char* other = std::getenv("PNEUSHIELD_DESIGN_BENCH_CONFIG");
    const ExperimentConfig config =
        LoadExperiment(other ? std::filesystem::path(other)
                             : source / "experiments" / "design_replace_intercar_damper.json");
    Prepared p;
    p.design = ParseDesignConfig(config, source);  // repo-relative dataset paths
    p.design.study.min_subunit_count = 1;
    p.design.study.max_subunit_count = 10;
    const DesignTargetValues target =
        EvaluateTarget(p.design.target, p.design.amplitudes_m, p.design.BandFrequencies(), p.design.solver);
    p.problem = DesignProblem::FromTarget(target, p.design.objective, p.design.weights, p.design.constraints,
                                          p.design.solver);
    return p;
  }();
  return prepared;
}

void BM_DesignReplaceIntercarDamper(benchmark::State& state) {
  const int threads = static_cast<int>(state.range(0));
  const Prepared* p = nullptr;
  try {
    p = &Experiment();
  } catch (const std::exception& error) {
    state.SkipWithError(error.what());
    for (auto _ : state) {
    }
    return;
  }
  const DesignEvaluator evaluator(p->problem);
  DesignSearchResult result;
  double cpu_s = 0.0;
  for (auto _ : state) {
    const double cpu0 = ProcessCpuSeconds();
    result = RunDesignSearch(evaluator, p->design.study, threads);
    cpu_s += ProcessCpuSeconds() - cpu0;
    benchmark::DoNotOptimize(result.best);
  }
  // Process CPU time over wall time: 1 per busy thread. On a loaded machine the wall-clock speed-up
  // falls below this; the CPU time per evaluation stays comparable.
  state.counters["cpu_s"] = cpu_s;
  state.counters["cpu_per_wall"] = result.wall_time_s > 0.0 ? cpu_s / result.wall_time_s : 0.0;
  state.counters["threads"] = threads;
  state.counters["evaluations"] = static_cast<double>(result.evaluations);
  state.counters["failed"] = static_cast<double>(result.failed_evaluations);
  if (result.best >= 0) {
    state.counters["best_count"] = result.by_count[static_cast<std::size_t>(result.best)].subunit_count;
    state.counters["objective"] = result.by_count[static_cast<std::size_t>(result.best)].objective();
  }
  state.counters["cpu_ms_per_evaluation"] =
      result.evaluations ? 1e3 * cpu_s / static_cast<double>(result.evaluations) : 0.0;
}

BENCHMARK(BM_DesignReplaceIntercarDamper)->Arg(1)->Arg(2)->Iterations(1)->Unit(benchmark::kSecond)->UseRealTime();

}  // namespace

BENCHMARK_MAIN();
