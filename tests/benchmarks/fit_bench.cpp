// Fit speed: the prototype subunit set (all shipped conditions, datasets/subunit-prototype-synthetic,
// 3 free parameters as in experiments/fit_subunit_prototype.json) with the CVODES-sensitivity
// Jacobian against central differences, on one core. Counters: Ceres iterations, periodic
// steady states solved (simulations) and periods integrated. Targets (issue): sensitivities at
// least 3x faster than central differences; the whole fit in seconds.
// Also the residual Jacobian of one condition alone, the unit both modes repeat.
#include <benchmark/benchmark.h>

#include <string>

#include "pneushield/config/experiment.hpp"
#include "pneushield/fit/fit_config.hpp"
#include "pneushield/io/data_section.hpp"

namespace pneushield {
namespace {

struct PrototypeSet {
  FitSpec spec;
  std::vector<FitCondition> conditions;
};

const PrototypeSet& Prototype() {
  static const PrototypeSet set = [] {
    const std::string root = PNEUSHIELD_SOURCE_DIR;
    nlohmann::json raw = ReadJsonFile(root + "/experiments/fit_subunit_prototype.json");
    raw["data"]["files"] = {root + "/datasets/subunit-prototype-synthetic/*.csv"};
    const ExperimentConfig config = ParseExperiment(raw);
    PrototypeSet s;
    s.spec = ParseFitSpec(config);
    s.spec.options.threads = 1;
    const DataSection data = ParseDataSection(config.data, "data");
    for (const PreprocessedLoop& loop : LoadMeasuredLoops(data, 1)) s.conditions.push_back(MakeFitCondition(loop, s.spec.weights));
    return s;
  }();
  return set;
}

void Fit(benchmark::State& state, FitJacobian jacobian) {
  const PrototypeSet& set = Prototype();
  FitOptions options = set.spec.options;
  options.residuals.jacobian = jacobian;
  FitResult result;
  for (auto _ : state) {
    result = FitParameters(set.spec.model, set.spec.free, set.conditions, options);
    benchmark::DoNotOptimize(result.cost);
  }
  state.counters["conditions"] = static_cast<double>(set.conditions.size());
  state.counters["iterations"] = result.iterations;
  state.counters["simulations"] = static_cast<double>(result.simulations);
  state.counters["periods"] = static_cast<double>(result.periods_integrated);
  state.counters["converged"] = result.converged ? 1.0 : 0.0;
  state.counters["discharge_coefficient"] = result.parameters[0].value;
}

void BM_FitPrototypeSensitivity(benchmark::State& state) { Fit(state, FitJacobian::kSensitivity); }
void BM_FitPrototypeCentral(benchmark::State& state) { Fit(state, FitJacobian::kCentral); }

// One condition's residuals and Jacobian at the nominal parameters, warm-started as inside a fit.
void Jacobian(benchmark::State& state, FitJacobian jacobian) {
  const PrototypeSet& set = Prototype();
  ResidualOptions options = set.spec.options.residuals;
  options.jacobian = jacobian;
  ConditionEvaluator evaluator(set.spec.model, set.spec.free, set.conditions[8], options);
  // Two nearby points in turn (as an optimiser's successive iterates), each warm-started from the other.
  std::vector<double> values[2];
  for (const FreeParameter& p : set.spec.free) {
    values[0].push_back(p.initial);
    values[1].push_back(p.initial * (1.0 + 1e-3));
  }
  (void)evaluator.Evaluate(values[1], false);
  int simulations = 0;
  std::size_t turn = 0;
  for (auto _ : state) {
    const ResidualEvaluation e = evaluator.Evaluate(values[turn ^= 1], true);
    benchmark::DoNotOptimize(e.jacobian.data());
    simulations = e.simulations;
  }
  state.counters["simulations"] = simulations;
}

void BM_ConditionJacobianSensitivity(benchmark::State& state) { Jacobian(state, FitJacobian::kSensitivity); }
void BM_ConditionJacobianCentral(benchmark::State& state) { Jacobian(state, FitJacobian::kCentral); }

BENCHMARK(BM_FitPrototypeSensitivity)->Unit(benchmark::kSecond)->UseRealTime()->Iterations(1)->Repetitions(3)
    ->ReportAggregatesOnly(true);
BENCHMARK(BM_FitPrototypeCentral)->Unit(benchmark::kSecond)->UseRealTime()->Iterations(1)->Repetitions(3)
    ->ReportAggregatesOnly(true);
BENCHMARK(BM_ConditionJacobianSensitivity)->Unit(benchmark::kMillisecond)->Repetitions(5)->ReportAggregatesOnly(true);
BENCHMARK(BM_ConditionJacobianCentral)->Unit(benchmark::kMillisecond)->Repetitions(5)->ReportAggregatesOnly(true);

}  // namespace
}  // namespace pneushield

BENCHMARK_MAIN();
