// Google Benchmark of the orb design's pose-graph optimization on a graph of loop-closure
// size: n poses on laps of a 20 m square with drifting odometry, the loop edges a lap
// apart and some short-range edges. Run: build/tests/estimation_benchmark
// --benchmark_filter=PoseGraph
#include <benchmark/benchmark.h>

#include <algorithm>

#include "orb_pose_graph_paths.hpp"

namespace clb::estimation::orb {
namespace {
using namespace paths;

void optimizeLaps(benchmark::State& state) {
  const int n = static_cast<int>(state.range(0)), per_lap = 160;
  const std::vector<SE3> lap = squarePath(per_lap, 20.0, true);
  std::vector<SE3> truth;
  for (int k = 0; k < n; ++k) truth.push_back(lap[static_cast<std::size_t>(k % per_lap)]);
  auto [edges, chain] = driftingOdometry(truth, 0.05, 1.005);
  edges.push_back(edgeBetween(truth, n - 1, 0));
  for (int k = per_lap; k < n; ++k)
    edges.push_back(edgeBetween(truth, k - per_lap, k));  // the place seen a lap ago
  for (int k = 0; k + 3 < n && edges.size() < 2 * static_cast<std::size_t>(n); k += 17) {
    edges.push_back(edgeBetween(truth, k, k + 3));
  }
  PoseGraphSummary s;
  double worst_m = 0.0;
  for (auto _ : state) {
    state.PauseTiming();
    PoseGraph g = graphOf(chain, edges);
    state.ResumeTiming();
    s = optimizePoseGraph(g);
    state.PauseTiming();
    worst_m = 0.0;
    for (std::size_t k = 0; k < truth.size(); ++k)
      worst_m = std::max(worst_m, translationError(g.T_w_c[k], truth[k]));
    state.ResumeTiming();
  }
  state.counters["edges"] = static_cast<double>(edges.size());
  state.counters["iterations"] = s.iterations;
  state.counters["cost_ratio"] = s.final_cost / s.initial_cost;
  state.counters["worst_position_error_m"] = worst_m;
}
BENCHMARK(optimizeLaps)->Arg(1000)->Arg(3000)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace clb::estimation::orb
