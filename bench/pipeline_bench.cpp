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

void BM_Solve(benchmark::State& state) {
  const RandomPolycube& m = mesh(int(state.range(0)), int(state.range(1)));
  // A 45 x 45 pillar grid has arcs of about 1% of the diagonal: allow 0.1%.
  SolveOptions options;
  options.embedding.min_length = 1e-3;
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

void solve_sizes(benchmark::internal::Benchmark* b) {
  for (int triangles : {10'000, 100'000, 1'000'000})
    for (int patches : {10, 100, 1'000, 10'000})
      if (triangles >= 60 * patches) b->Args({triangles, patches});
}

BENCHMARK(BM_Solve)->Apply(solve_sizes)->Unit(benchmark::kMillisecond)->Iterations(3);

}  // namespace
}  // namespace polycube
