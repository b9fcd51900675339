// Parameterization (item 6: the polycube mesh) on PillarGrid meshes of 100K and 1M triangles
// with about 10, 100 and 1,000 patches; the solve runs once outside the timing. Targets on two
// cores: 100K triangles under 2 s, 1M under 20 s.
#include "polycube/parameterization.h"
#include "fixtures.h"

#include <benchmark/benchmark.h>

#include <cmath>
#include <map>
#include <stdexcept>

namespace polycube {
namespace {

const bench::Solved& solved(int triangles, int patches) {
  static std::map<std::pair<int, int>, bench::Solved> cache;
  const auto key = std::make_pair(triangles, patches);
  auto it = cache.find(key);
  if (it != cache.end()) return it->second;
  RandomPolycubeOptions o = bench::pillar_grid(patches, triangles);
  o.smooth = 0.3;
  return cache.emplace(key, bench::solved(o)).first->second;
}

void BM_Parameterize(benchmark::State& state) {
  const bench::Solved& c = solved(int(state.range(0)), int(state.range(1)));
  bench::StageTimes times;
  ParameterizationResult r;
  for (auto _ : state) {
    r = parameterize(c.solution);
    if (!r.report.ok() || r.param.inverted || r.param.degenerate) throw std::runtime_error("bench map folds");
    times.add(r.time_ms);
  }
  times.report(state);
  state.counters["triangles"] = double(c.mesh.F.rows());
  state.counters["patches"] = c.mesh.patches;
  state.counters["split"] = r.param.split_vertices;
  state.counters["untangled"] = r.param.untangled_patches;
  state.counters["dirichlet"] = r.param.dirichlet_mean;
}

BENCHMARK(BM_Parameterize)
    ->ArgsProduct({{100'000, 1'000'000}, {10, 100, 1'000}})
    ->Unit(benchmark::kMillisecond)
    ->Iterations(2)
    ->UseRealTime();

}  // namespace
}  // namespace polycube
