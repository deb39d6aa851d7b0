// Google Benchmark of the good-feature selection: time per frame for n candidates and a
// budget of k, greedy against stochastic greedy. Run: build/tests/estimation_benchmark
#include <benchmark/benchmark.h>

#include "clbench/estimation/gf/good_features.hpp"

namespace clb::estimation::gf {
namespace {

std::vector<FeatureJacobian> candidates(std::size_t n) {
  const sensors::CameraParams camera;
  Rng rng(1);
  std::vector<FeatureJacobian> out;
  for (std::size_t i = 0; i < n; ++i) {
    const double z = rng.uniform(1.0, 10.0);
    const Vec3 p(rng.uniform(-0.9, 0.9) * z, rng.uniform(-0.6, 0.6) * z, z);
    out.push_back(projectionJacobian(p, camera, 1.0, rng.uniform() < 0.7));
  }
  return out;
}

void selection(benchmark::State& state, Selection kind) {
  const std::vector<FeatureJacobian> c = candidates(static_cast<std::size_t>(state.range(0)));
  GoodFeatureParams params;
  params.budget = static_cast<int>(state.range(1));
  params.selection = kind;
  Rng rng(2);
  for (auto _ : state) benchmark::DoNotOptimize(selectGoodFeatures(c, params, &rng).logdet);
}

void BM_Greedy(benchmark::State& state) { selection(state, Selection::kGreedy); }
void BM_StochasticGreedy(benchmark::State& state) {
  selection(state, Selection::kStochasticGreedy);
}

BENCHMARK(BM_Greedy)->Args({300, 100})->Args({1000, 100})->Unit(benchmark::kMillisecond);
BENCHMARK(BM_StochasticGreedy)->Args({300, 100})->Args({1000, 100})->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace clb::estimation::gf
