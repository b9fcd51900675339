// Benchmark inputs: PillarGrid polycubes sized by patch count.
#pragma once

#include "polycube/random_polycube.h"

#include <algorithm>
#include <cmath>

namespace polycube::bench {

// A plate with n x n pillars has 6 + 5 n^2 patches; n is the closest to the requested count.
inline RandomPolycubeOptions pillar_grid(int patches, int target_triangles) {
  RandomPolycubeOptions o;
  o.pillars = std::max(1, int(std::lround(std::sqrt((patches - 6) / 5.0))));
  o.target_triangles = target_triangles;
  return o;
}

}  // namespace polycube::bench
