// ShapeSpace: evaluating node positions from offsets (target: 1,000 patches < 1 ms), and the
// cost of the shape-space dimension by offsets (|P| - 3 from build_shape_space) against the
// paper's way (build W of Alg. 2 + Eqs. 3-4, nullity by SuiteSparseQR), on PillarGrid graphs
// of about 10, 100, 1,000 and 10,000 patches.
#include "fixtures.h"
#include "polycube/shape_space.h"

#include <benchmark/benchmark.h>

#include <chrono>
#include <cmath>
#include <map>
#include <stdexcept>

namespace polycube {
namespace {

struct BenchGraph {
  LayoutGraph graph;
  Coloring coloring;
  ShapeSpace space;
};

const BenchGraph& pillar_graph(int patches) {
  static std::map<int, BenchGraph> cache;
  auto it = cache.find(patches);
  if (it != cache.end()) return it->second;
  RandomPolycubeOptions o = bench::pillar_grid(patches, 24 * patches);  // a few per patch side
  o.random_pose = false;
  const RandomPolycube pc = random_polycube(o);
  LayoutGraphResult g = build_layout_graph(pc.V, pc.F, pc.seams);
  if (!g.report.ok()) throw std::runtime_error("bench graph: " + g.report.errors[0].message);
  ColoringResult c = color_arcs(g.graph, pc.V, pc.F);
  if (!c.report.ok()) throw std::runtime_error("bench coloring: " + c.report.errors[0].message);
  ShapeSpaceResult s = build_shape_space(g.graph, c.coloring);
  BenchGraph& b = cache[patches];
  b.graph = std::move(g.graph);
  b.coloring = std::move(c.coloring);
  b.space = std::move(s.space);
  return b;
}

void set_graph_counters(benchmark::State& state, const BenchGraph& b) {
  state.counters["patches"] = b.graph.num_patches();
  state.counters["nodes"] = b.graph.num_nodes();
  state.counters["holes"] = b.graph.inner_loops;
}

void BM_Evaluate(benchmark::State& state) {
  const BenchGraph& b = pillar_graph(int(state.range(0)));
  const Eigen::VectorXd base = Eigen::VectorXd::LinSpaced(b.space.num_patches(), 0.0, 1.0);
  const Eigen::VectorXd coef = Eigen::VectorXd::Constant(b.space.dimension(), 0.25);
  for (auto _ : state) benchmark::DoNotOptimize(b.space.evaluate(base, coef).data());
  set_graph_counters(state, b);
}

// Dimension the offset way: building the space is the whole computation.
void BM_DimensionByOffsets(benchmark::State& state) {
  const BenchGraph& b = pillar_graph(int(state.range(0)));
  for (auto _ : state)
    benchmark::DoNotOptimize(build_shape_space(b.graph, b.coloring).space.dimension());
  set_graph_counters(state, b);
}

void BM_DimensionByW(benchmark::State& state) {
  const BenchGraph& b = pillar_graph(int(state.range(0)));
  for (auto _ : state)
    benchmark::DoNotOptimize(nullity(build_w_system(b.graph, b.coloring, b.space).W));
  set_graph_counters(state, b);
}

// Both paths timed in every iteration; offset_over_w is their time ratio, w_nullity_ok checks
// that both give |P| - 3.
void BM_DimensionRatio(benchmark::State& state) {
  using Clock = std::chrono::steady_clock;
  const BenchGraph& b = pillar_graph(int(state.range(0)));
  double offset_s = 0, w_s = 0;
  bool agree = true;
  for (auto _ : state) {
    const auto t0 = Clock::now();
    const int d_offsets = build_shape_space(b.graph, b.coloring).space.dimension();
    const auto t1 = Clock::now();
    const int d_w = nullity(build_w_system(b.graph, b.coloring, b.space).W);
    const auto t2 = Clock::now();
    agree &= d_offsets == d_w && d_w == b.graph.num_patches() - 3;
    offset_s += std::chrono::duration<double>(t1 - t0).count();
    w_s += std::chrono::duration<double>(t2 - t1).count();
    state.SetIterationTime(std::chrono::duration<double>(t2 - t0).count());
  }
  state.counters["offset_over_w"] = offset_s / w_s;
  state.counters["w_nullity_ok"] = agree;
  set_graph_counters(state, b);
}

#define PATCH_COUNTS Arg(10)->Arg(100)->Arg(1000)->Arg(10000)
BENCHMARK(BM_Evaluate)->PATCH_COUNTS->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_DimensionByOffsets)->PATCH_COUNTS->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_DimensionByW)->PATCH_COUNTS->Unit(benchmark::kMillisecond);
BENCHMARK(BM_DimensionRatio)->PATCH_COUNTS->UseManualTime()->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace polycube
