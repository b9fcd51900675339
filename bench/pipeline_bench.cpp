// Items 1-5 of the solver (layout graph, coloring, shape space, embedding, polycube with its
// validity check) per stage, on PillarGrid meshes of 10K, 100K and 1M triangles with about
// 10, 100, 1,000 and 10,000 patches. Targets: 1M triangles and 1,000 patches under 1 s in all,
// and time linear in the mesh size (1M vs 100K <= 12x).
#include "fixtures.h"
#include "polycube/solve.h"

#include <benchmark/benchmark.h>

#include <cmath>
#include <map>
#include <stdexcept>

namespace polycube {
namespace {

const RandomPolycube& mesh(int triangles, int patches) {
  static std::map<std::pair<int, int>, RandomPolycube> cache;
  const auto key = std::make_pair(triangles, patches);
  auto it = cache.find(key);
  if (it != cache.end()) return it->second;
  RandomPolycubeOptions o = bench::pillar_grid(patches, triangles);
  return cache[key] = random_polycube(o);
}

// Solves the mesh of (triangles, patches) = (range 0, range 1) with `options`, per stage.
void solve_and_time(benchmark::State& state, const SolveOptions& options) {
  const RandomPolycube& m = mesh(int(state.range(0)), int(state.range(1)));
  bench::StageTimes times;
  for (auto _ : state) {
    const Solution s = solve(m.V, m.F, m.seams, options);
    if (!s.ok() || !s.validity.valid) throw std::runtime_error("bench mesh did not solve");
    times.add(s.time_ms);
  }
  times.report(state);
  state.counters["triangles"] = double(m.F.rows());
  state.counters["patches"] = m.patches;
}

void BM_Solve(benchmark::State& state) {
  // A 45 x 45 pillar grid has arcs of about 1% of the diagonal: allow 0.1%.
  SolveOptions options;
  options.embedding.min_length = 1e-3;
  solve_and_time(state, options);
}

// The same with the default options, as a user solves it: the grid's short arcs and narrow
// gaps are features (EmbeddingOptions::min_length_floor), not grown to 1%.
void BM_SolveDefault(benchmark::State& state) { solve_and_time(state, {}); }

void solve_sizes(benchmark::internal::Benchmark* b) {
  for (int triangles : {10'000, 100'000, 1'000'000})
    for (int patches : {10, 100, 1'000, 10'000})
      if (triangles >= 60 * patches) b->Args({triangles, patches});
}

BENCHMARK(BM_Solve)->Apply(solve_sizes)->Unit(benchmark::kMillisecond)->Iterations(3);
BENCHMARK(BM_SolveDefault)
    ->Args({1'000'000, 1'000})
    ->Args({1'000'000, 10'000})
    ->Unit(benchmark::kMillisecond)
    ->Iterations(3);

// A double cone: two apexes of valence n, 2n triangles. The graph's half-edge look-ups were
// linear in the valence, so the apexes cost n^2 (95 s at 100K triangles); 10x n should now
// cost about 10x.
void BM_LayoutGraphCone(benchmark::State& state) {
  const int n = int(state.range(0));
  RowMatrixX3d V(n + 2, 3);
  RowMatrixX3i F(2 * n, 3);
  V.row(0) << 0, 0, 1;
  V.row(1) << 0, 0, -1;
  for (int k = 0; k < n; ++k) {
    V.row(2 + k) << std::cos(2 * M_PI * k / n), std::sin(2 * M_PI * k / n), 0;
    const int a = 2 + k, b = 2 + (k + 1) % n;
    F.row(2 * k) << 0, a, b;
    F.row(2 * k + 1) << 1, b, a;
  }
  for (auto _ : state) {
    const LayoutGraphResult r = build_layout_graph(V, F, RowMatrixX2i(0, 2));
    // One patch: too few for a polycube, and nothing else wrong with the mesh.
    if (r.report.errors.size() != 1 || r.report.errors[0].code != ErrorCode::TooFewPatches)
      throw std::runtime_error("the cone is a valid closed mesh");
  }
  state.counters["triangles"] = double(F.rows());
}

BENCHMARK(BM_LayoutGraphCone)->Arg(5'000)->Arg(50'000)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace polycube
