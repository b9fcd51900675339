// Layout proposal per step (orientation, labeling, repair, arcs) on deformed random polycubes
// of 10K and 100K triangles. Target: 100K triangles under 10 s in all. And the search for handles
// too small for a tunnel (fill_small_handles; the report of an invalid proposal runs it too),
// up to 1M triangles: it must stay linear.
#include "fixtures.h"
#include "polycube/proposal.h"
#include "polycube/random_polycube.h"

#include <benchmark/benchmark.h>

#include <map>
#include <stdexcept>

namespace polycube {
namespace {

const RandomPolycube& mesh(int triangles) {
  static std::map<int, RandomPolycube> cache;
  auto it = cache.find(triangles);
  if (it != cache.end()) return it->second;
  RandomPolycubeOptions o;
  o.seed = 3, o.genus = 1, o.boxes = 4, o.target_triangles = triangles;
  o.smooth = 0.3, o.bend = 0.3, o.noise = 0.1;
  return cache[triangles] = random_polycube(o);
}

void BM_Propose(benchmark::State& state) {
  const RandomPolycube& m = mesh(int(state.range(0)));
  bench::StageTimes times;
  for (auto _ : state) {
    const Proposal p = propose_layout(m.V, m.F);
    if (!p.valid) throw std::runtime_error("bench mesh gave no valid proposal");
    times.add(p.time_ms);
    state.counters["charts"] = p.charts;
  }
  times.report(state);
  state.counters["triangles"] = double(m.F.rows());
}

BENCHMARK(BM_Propose)->Arg(10'000)->Arg(100'000)->Unit(benchmark::kMillisecond)->Iterations(2);

// Args: triangles, max_area in units of 1e-4 (20: the default, the size of scan defects; 500:
// 5 %, the proposal's hint when a valid layout does not go through). The bench mesh's tunnel
// lies in neither.
void BM_FillSmallHandles(benchmark::State& state) {
  const RandomPolycube& m = mesh(int(state.range(0)));
  FillHandlesOptions o;
  o.max_area = 1e-4 * double(state.range(1));
  for (auto _ : state) {
    const FilledMesh f = fill_small_handles(m.V, m.F, o);
    if (f.filled != 0) throw std::runtime_error("a tunnel of the bench mesh was filled");
  }
  state.counters["triangles"] = double(m.F.rows());
}

BENCHMARK(BM_FillSmallHandles)
    ->Args({100'000, 20})->Args({1'000'000, 20})->Args({100'000, 500})->Args({1'000'000, 500})
    ->Unit(benchmark::kMillisecond)->Iterations(2);

}  // namespace
}  // namespace polycube
