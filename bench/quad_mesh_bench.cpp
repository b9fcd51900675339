// Quad meshing (Sec. 6.2) per stage on a strongly smoothed random polycube of 100K and 1M
// triangles, whose quads at h = 0.1 fold at two corners: the untangling pass off and on, and
// at h = 0.02 (nothing to untangle). The solve runs once outside the timing. Target: the pass a
// small fraction of quad_mesh.
#include "polycube/quad_mesh.h"
#include "fixtures.h"

#include <benchmark/benchmark.h>

#include <map>
#include <stdexcept>

namespace polycube {
namespace {

const bench::Solved& solved(int triangles) {
  static std::map<int, bench::Solved> cache;
  auto it = cache.find(triangles);
  if (it != cache.end()) return it->second;
  RandomPolycubeOptions o;
  o.seed = 4;
  o.target_triangles = triangles;
  o.smooth = 1.0;
  return cache.emplace(triangles, bench::solved(o)).first->second;
}

void BM_QuadMesh(benchmark::State& state) {
  const bench::Solved& c = solved(int(state.range(0)));
  QuadMeshOptions options;
  options.grid.size = state.range(1) / 1000.0;
  options.untangle.enabled = state.range(2) != 0;
  bench::StageTimes times;
  QuadMeshResult r;
  for (auto _ : state) {
    r = quad_mesh(c.solution, options);
    if (!r.report.ok()) throw std::runtime_error(r.report.errors[0].message);
    times.add(r.time_ms);
  }
  times.report(state);
  state.counters["triangles"] = double(c.mesh.F.rows());
  state.counters["quads"] = r.quality.faces;
  state.counters["inverted"] = r.quality.inverted;
  state.counters["min_sj"] = r.quality.min_scaled_jacobian;
  state.counters["mean_sj"] = r.quality.mean_scaled_jacobian;
  state.counters["hausdorff"] = r.quality.hausdorff;
}

// {input triangles, h in thousandths of the diagonal, untangle off/on}
BENCHMARK(BM_QuadMesh)
    ->Args({100'000, 100, 0})->Args({100'000, 100, 1})
    ->Args({1'000'000, 100, 0})->Args({1'000'000, 100, 1})->Args({1'000'000, 20, 1})
    ->Unit(benchmark::kMillisecond)->Iterations(1)->UseRealTime();

}  // namespace
}  // namespace polycube
