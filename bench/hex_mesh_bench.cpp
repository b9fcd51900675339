// Hex meshing (Sec. 6.3) per stage on random deformed polycubes of genus 1: input triangles
// (which set the tet count: the interior is as fine as the surface) and cell size h. Target: a
// 100K-tet input under 30 s in all.
#include "fixtures.h"
#include "polycube/hex_mesh.h"
#include "polycube/random_polycube.h"

#include <benchmark/benchmark.h>

#include <stdexcept>

namespace polycube {
namespace {

void BM_HexMesh(benchmark::State& state) {
  RandomPolycubeOptions o;
  o.seed = 21;
  o.genus = 1;
  o.target_triangles = int(state.range(0));
  o.smooth = 0.4;
  o.bend = 0.3;
  o.noise = 0.1;
  const RandomPolycube m = random_polycube(o);
  const Solution s = solve(m.V, m.F, m.seams);
  if (!s.ok() || !s.validity.valid) throw std::runtime_error("bench mesh did not solve");
  HexMeshOptions options;
  options.grid.size = state.range(1) / 1000.0;
  bench::StageTimes times;
  HexMeshResult r;
  for (auto _ : state) {
    r = hex_mesh(s, m.V, m.F, {}, options);
    if (!r.report.ok()) throw std::runtime_error(r.report.errors[0].message);
    times.add(r.time_ms);
  }
  times.report(state);
  state.counters["triangles"] = double(m.F.rows());
  state.counters["tets"] = double(r.tets.T.rows());
  state.counters["hexes"] = double(r.mesh.H.rows());
  state.counters["min_sj"] = r.quality.min_scaled_jacobian;
  state.counters["mean_sj"] = r.quality.mean_scaled_jacobian;
}

// {input triangles, h in thousandths of the diagonal}
BENCHMARK(BM_HexMesh)->Args({3000, 50})->Args({10000, 30})->Args({12000, 20})
    ->Unit(benchmark::kMillisecond)->Iterations(1);

}  // namespace
}  // namespace polycube
