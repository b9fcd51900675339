// Hash of integer grid points, for the maps and sets of lattice points that the integer
// polycube's stages keep (the quad layout's points, the hex grid's cells and vertices).
#pragma once

#include <Eigen/Core>

#include <cstddef>

namespace polycube::detail {

struct GridKey {
  std::size_t operator()(const Eigen::Vector3i& p) const {
    return std::size_t(p.x()) * 73856093u ^ std::size_t(p.y()) * 19349663u ^ std::size_t(p.z()) * 83492791u;
  }
};

}  // namespace polycube::detail
