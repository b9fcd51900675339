// Hex meshing (Sec. 6.3) per stage: on random deformed polycubes of genus 1 by input triangles and
// cell size h, and on the CAD parts of tests/cad/make_parts.py (proposed seams, about 4,000
// surface cells) when POLYCUBE_CAD_DIR holds them (bench/cad_table.py makes them in build/cad).
// Targets: 20K-triangle parts under 30 s for the whole command, 100K under 2 minutes.
#include "fixtures.h"
#include "polycube/hex_mesh.h"
#include "polycube/obj_io.h"
#include "polycube/proposal.h"
#include "polycube/random_polycube.h"

#include <benchmark/benchmark.h>

#include <cstdlib>
#include <filesystem>
#include <stdexcept>

namespace polycube {
namespace {

void run(benchmark::State& state, const Solution& s, const HexMeshOptions& options) {
  bench::StageTimes times;
  HexMeshResult r;
  for (auto _ : state) {
    r = hex_mesh(s, options);
    if (!r.report.ok()) throw std::runtime_error(r.report.errors[0].message);
    times.add(r.time_ms);
  }
  times.report(state);
  state.counters["triangles"] = double(s.input->F.rows());
  state.counters["hexes"] = double(r.mesh.H.rows());
  state.counters["inverted"] = r.quality.inverted;
  state.counters["min_sj"] = r.quality.min_scaled_jacobian;
  state.counters["mean_sj"] = r.quality.mean_scaled_jacobian;
}

void BM_HexMesh(benchmark::State& state) {
  RandomPolycubeOptions o;
  o.seed = 21;
  o.genus = 1;
  o.target_triangles = int(state.range(0));
  o.smooth = 0.4;
  o.bend = 0.3;
  o.noise = 0.1;
  const bench::Solved c = bench::solved(o);
  HexMeshOptions options;
  options.grid.size = state.range(1) / 1000.0;
  run(state, c.solution, options);
}

// {input triangles, h in thousandths of the diagonal}
BENCHMARK(BM_HexMesh)->Args({3000, 50})->Args({10000, 30})->Args({12000, 20})->Args({100000, 30})
    ->Unit(benchmark::kMillisecond)->Iterations(1);

void BM_HexMeshCad(benchmark::State& state, const char* part) {
  const char* dir = std::getenv("POLYCUBE_CAD_DIR");
  const std::filesystem::path path = std::filesystem::path(dir ? dir : "build/cad") / (std::string(part) + ".obj");
  if (!std::filesystem::exists(path)) return state.SkipWithError(("no " + path.string()).c_str());
  const ObjMesh m = read_mesh(path.string());
  const Proposal p = propose_layout(m.V, m.F);
  if (!p.maps) return state.SkipWithError("the proposal did not go through");
  const Solution s = solve(m.V, m.F, p.seams);
  HexMeshOptions options;
  options.grid.cells = 4000;
  run(state, s, options);
}

BENCHMARK_CAPTURE(BM_HexMeshCad, through_hole, "through_hole")->Unit(benchmark::kMillisecond)->Iterations(1);
BENCHMARK_CAPTURE(BM_HexMeshCad, twisted_hole, "twisted_hole")->Unit(benchmark::kMillisecond)->Iterations(1);
BENCHMARK_CAPTURE(BM_HexMeshCad, plate_holes_100k, "plate_holes_100k")->Unit(benchmark::kMillisecond)->Iterations(1);

}  // namespace
}  // namespace polycube
