// Planar polygons with holes: area, ear-clipping triangulation after bridging the holes, and a
// Hertel-Mehlhorn merge into convex pieces, all without new vertices. Internal to Polycube.
#pragma once

#include <Eigen/Core>

#include <array>
#include <vector>

namespace polycube::detail {

using Ring = std::vector<Eigen::Vector2d>;

// Shoelace area, positive for counter-clockwise.
double signed_area(const Ring& ring);

// Even-odd point test against closed rings; points on an edge count as inside.
bool inside_or_on(const Ring& ring, const Eigen::Vector2d& p);

// loops[0] outer (counter-clockwise), loops[1..] holes (clockwise). Vertices are numbered
// loop by loop, as if concatenated. Returns counter-clockwise triangles covering the region.
std::vector<std::array<int, 3>> triangulate(const std::vector<Ring>& loops);

// Merges triangles across interior edges while the union stays convex (Hertel-Mehlhorn).
// points  concatenated vertices, triangles from triangulate(); returns counter-clockwise pieces.
std::vector<std::vector<int>> convex_pieces(const Ring& points,
                                            const std::vector<std::array<int, 3>>& triangles);

}  // namespace polycube::detail
