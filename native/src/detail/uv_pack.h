// Shelf packing of axis-aligned rectangles into the unit square with one common scale, each
// rectangle possibly turned by 90 degrees (never mirrored, never scaled on its own). Internal to
// Parameterization.
#pragma once

#include <Eigen/Core>

#include <vector>

namespace polycube::detail {

struct Packing {
  double scale = 0;                     // unit-square units per input unit, the same for all
  std::vector<Eigen::Vector2d> origin;  // lower-left corner of each placed (turned) rectangle
  std::vector<char> turned;             // rectangle i stands on its side: width <-> height
};

// sizes  #R (width, height), positive; margin  free space around each rectangle.
// Returns the largest scale found by bisection at which the shelves fit.
Packing pack_rectangles(const std::vector<Eigen::Vector2d>& sizes, double margin);

}  // namespace polycube::detail
