// bench/dae_bench.cpp — cost of the residual, the AD Jacobian and whole runs, against model size.
//
//   ./build/bench/flexframe_bench --benchmark_repetitions=5 --benchmark_report_aggregates_only
#include <benchmark/benchmark.h>

#include "flexframe/core/assembler.hpp"
#include "flexframe/solver/ida_solver.hpp"
#include "models/registry.hpp"

namespace flexframe {
namespace {

struct Scene {
  std::unique_ptr<Model> model;
  Dae dae;
};

Scene chain(int n) {
  const ModelSpec& spec = find_model("PendulumChain");
  auto model = build_model(spec, resolve_params(spec, {{"n", static_cast<double>(n)}}));
  Dae dae = assemble(*model, spec.name);
  return {std::move(model), std::move(dae)};
}

void BM_Residual(benchmark::State& state) {
  Scene s = chain(static_cast<int>(state.range(0)));
  auto ws = s.dae.make_workspace();
  std::vector<double> y = s.dae.start(), yp(s.dae.size(), 0.0), r(s.dae.size());
  for (auto _ : state) {
    s.dae.residual(0.1, y.data(), yp.data(), r.data(), ws);
    benchmark::DoNotOptimize(r.data());
  }
  state.counters["unknowns"] = s.dae.size();
  state.SetComplexityN(state.range(0));
}
BENCHMARK(BM_Residual)->Arg(1)->Arg(10)->Arg(100)->Arg(1000)->Complexity();

void BM_Jacobian(benchmark::State& state) {
  Scene s = chain(static_cast<int>(state.range(0)));
  auto ws = s.dae.make_workspace();
  std::vector<double> y = s.dae.start(), yp(s.dae.size(), 0.0), values(s.dae.nnz());
  for (auto _ : state) {
    s.dae.jacobian(0.1, 100.0, y.data(), yp.data(), values.data(), ws);
    benchmark::DoNotOptimize(values.data());
  }
  state.counters["nnz"] = s.dae.nnz();
  state.SetComplexityN(state.range(0));
}
BENCHMARK(BM_Jacobian)->Arg(1)->Arg(10)->Arg(100)->Arg(1000)->Complexity();

void BM_Assemble(benchmark::State& state) {
  for (auto _ : state) benchmark::DoNotOptimize(chain(static_cast<int>(state.range(0))).dae.size());
  state.SetComplexityN(state.range(0));
}
BENCHMARK(BM_Assemble)->Arg(10)->Arg(100)->Arg(1000)->Unit(benchmark::kMillisecond)->Complexity();

/// Building and assembling ForceXZTorqueXZ against the number of beam elements: invariants,
/// pattern, colouring and structure analysis, all linear in nelm.
void BM_AssembleBeam(benchmark::State& state) {
  const ModelSpec& spec = find_model("ForceXZTorqueXZ");
  const ParamValues p = resolve_params(spec, {{"nelm", static_cast<double>(state.range(0))}});
  for (auto _ : state) {
    auto model = build_model(spec, p);
    benchmark::DoNotOptimize(assemble(*model, spec.name).size());
  }
  state.SetComplexityN(state.range(0));
}
BENCHMARK(BM_AssembleBeam)
    ->Arg(10)
    ->Arg(100)
    ->Arg(1000)
    ->Unit(benchmark::kMillisecond)
    ->Complexity(benchmark::oN);

/// Whole runs: 10 s of the 10° pendulum (the closing-note figure), 1 s of chains.
void BM_SimulatePendulum(benchmark::State& state) {
  const ModelSpec& spec = find_model("Pendulum");
  auto model = build_model(spec, resolve_params(spec, {}));
  Dae dae = assemble(*model, spec.name);
  SolverOptions o = spec.defaults;
  SolverStats stats;
  for (auto _ : state) stats = simulate(dae, o, [](double, const double*, const double*) {});
  state.counters["steps"] = static_cast<double>(stats.steps);
  state.counters["residuals"] = static_cast<double>(stats.residual_evals);
  state.counters["jacobians"] = static_cast<double>(stats.jacobian_evals);
}
BENCHMARK(BM_SimulatePendulum)->Unit(benchmark::kMillisecond);

void BM_SimulateChain(benchmark::State& state) {
  Scene s = chain(static_cast<int>(state.range(0)));
  SolverOptions o;
  o.t_end = 1.0;
  SolverStats stats;
  for (auto _ : state) stats = simulate(s.dae, o, [](double, const double*, const double*) {});
  state.counters["steps"] = static_cast<double>(stats.steps);
  state.counters["unknowns"] = s.dae.size();
}
BENCHMARK(BM_SimulateChain)->Arg(2)->Arg(10)->Arg(100)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace flexframe
