// Exploration throughput on the shipped sweep (experiments/explore_orifice_volumes.json):
//   BM_ShippedSweep/threads:T   points per second on T worker threads (target: >= 1.8x from the
//                               second thread on two free cores);
//   BM_ShippedSweepJournal/J    one thread with (J = 1) and without (J = 0) the journal: the
//                               difference is the journaling overhead (target < 5 %);
//   BM_JournalAppend            cost of appending one row (write + batched fdatasync), to put the
//                               overhead in proportion to a point's cost.
// The sweep is sampled as shard 0 of 32 (every 32nd point: 64 points spread over the whole grid), so
// one iteration takes seconds, not minutes. Wall-clock times (UseRealTime); nothing is asserted.
#include <benchmark/benchmark.h>

#include <time.h>
#include <unistd.h>

#include <filesystem>
#include <memory>

#include "pneushield/explore/explore.hpp"
#include "pneushield/explore/journal.hpp"

namespace pneushield {
namespace {

namespace fs = std::filesystem;

const ExplorePlan& ShippedPlan() {
  static const std::unique_ptr<ExplorePlan> plan = [] {
    const ExperimentConfig config =
        LoadExperiment(fs::path(PNEUSHIELD_SOURCE_DIR) / "experiments" / "explore_orifice_volumes.json");
    return std::make_unique<ExplorePlan>(config, ParseExploreSpec(config));
  }();
  return *plan;
}

const Shard kSample{0, 32};

fs::path ScratchJournal() {
  const fs::path dir = fs::temp_directory_path() / ("pneushield_explore_bench_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  return dir / "journal.csv";
}

// CPU time of the whole process (all threads), to tell a slow machine from poor scaling: on a loaded
// machine points_per_s drops but cpu_ms_per_point stays.
double ProcessCpuSeconds() {
  timespec t{};
  ::clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &t);
  return static_cast<double>(t.tv_sec) + 1e-9 * static_cast<double>(t.tv_nsec);
}

void RunSample(benchmark::State& state, int threads, bool journal) {
  const ExplorePlan& plan = ShippedPlan();
  const fs::path path = ScratchJournal();
  long points = 0;
  const double cpu0 = ProcessCpuSeconds();
  for (auto _ : state) {
    state.PauseTiming();
    fs::remove(path);  // a fresh journal each time (an existing one would resume: nothing to do)
    state.ResumeTiming();
    ExploreRunOptions options;
    options.threads = threads;
    options.shard = kSample;
    if (journal) options.journal = path;
    const ExploreRunResult r = RunExplore(plan, options);
    benchmark::DoNotOptimize(r.results.rows.data());
    points += r.evaluated;
  }
  const double cpu_s = ProcessCpuSeconds() - cpu0;
  fs::remove_all(path.parent_path());
  state.counters["cpu_ms_per_point"] = points ? 1e3 * cpu_s / static_cast<double>(points) : 0.0;
  state.counters["points_per_s"] = benchmark::Counter(static_cast<double>(points), benchmark::Counter::kIsRate);
  state.counters["sweep_points"] = static_cast<double>(plan.size());
}

void BM_ShippedSweep(benchmark::State& state) { RunSample(state, static_cast<int>(state.range(0)), true); }
BENCHMARK(BM_ShippedSweep)->ArgName("threads")->Arg(1)->Arg(2)->UseRealTime()->Unit(benchmark::kSecond)
    ->Iterations(1)->Repetitions(3)->ReportAggregatesOnly(true);

void BM_ShippedSweepJournal(benchmark::State& state) { RunSample(state, 1, state.range(0) != 0); }
BENCHMARK(BM_ShippedSweepJournal)->ArgName("journal")->Arg(0)->Arg(1)->UseRealTime()->Unit(benchmark::kSecond)
    ->Iterations(1)->Repetitions(3)->ReportAggregatesOnly(true);

void BM_JournalAppend(benchmark::State& state) {
  const ExplorePlan& plan = ShippedPlan();
  const std::vector<TableCell> row = plan.EvaluatePoint(0);
  const fs::path path = ScratchJournal();
  fs::remove(path);
  {
    Journal journal(path, {plan.config_sha256(), "0/1", plan.columns()});
    for (auto _ : state) journal.Append(row);
  }
  fs::remove_all(path.parent_path());
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_JournalAppend)->UseRealTime()->Unit(benchmark::kMicrosecond);

}  // namespace
}  // namespace pneushield

BENCHMARK_MAIN();
