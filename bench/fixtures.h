// Benchmark inputs: PillarGrid polycubes sized by patch count, and solved generated meshes.
#pragma once

#include "polycube/random_polycube.h"
#include "polycube/solve.h"

#include <benchmark/benchmark.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <stdexcept>
#include <string>

namespace polycube::bench {

// A plate with n x n pillars has 6 + 5 n^2 patches; n is the closest to the requested count.
inline RandomPolycubeOptions pillar_grid(int patches, int target_triangles) {
  RandomPolycubeOptions o;
  o.pillars = std::max(1, int(std::lround(std::sqrt((patches - 6) / 5.0))));
  o.target_triangles = target_triangles;
  return o;
}

// A generated polycube solved on its own seams; a benchmark needs it valid.
struct Solved {
  RandomPolycube mesh;
  Solution solution;
};
inline Solved solved(const RandomPolycubeOptions& o) {
  Solved c{random_polycube(o), {}};
  c.solution = solve(c.mesh.V, c.mesh.F, c.mesh.seams);
  if (!c.solution.ok() || !c.solution.validity.valid) throw std::runtime_error("bench mesh did not solve");
  return c;
}

// Per-stage times (a result's time_ms) summed over the iterations and reported as means; the
// benchmark's own time is their total.
struct StageTimes {
  std::map<std::string, double> sum;
  void add(const std::map<std::string, double>& time_ms) {
    for (const auto& [stage, ms] : time_ms) sum[stage] += ms;
  }
  void report(benchmark::State& state) const {
    for (const auto& [stage, ms] : sum) state.counters[stage + "_ms"] = ms / double(state.iterations());
  }
};

}  // namespace polycube::bench
