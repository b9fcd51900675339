// One patch of an embedding as a planar face (its loops as 2D rings, the outer one by the
// embedded geometry): what Polycube's faces and the validity checks are made from. Internal to
// Polycube; it reads LayoutGraph and ShapeSpace, so it stands beside the stage, not in detail/.
#pragma once

#include "detail/face_polygons.h"
#include "polycube/shape_space.h"

#include <vector>

namespace polycube::detail {

// One patch as a planar face: loops in the graph's orientation, outer loop first as the
// embedded geometry says. 2D coordinates are (x_u, x_v) with u = axis+1, v = axis+2 (mod 3),
// so counter-clockwise in 2D is counter-clockwise seen from +e_axis.
struct FaceGeometry {
  int patch = -1, axis = 0, sign = 1;
  int u = 1, v = 2;
  std::vector<int> loop_order;      // graph loop index of loops[k]
  std::vector<std::vector<int>> loops;  // node ids
  std::vector<std::vector<int>> arcs;   // arcs[k][i] runs from loops[k][i] to loops[k][i+1]
  std::vector<Ring> rings;              // 2D positions of loops
  std::vector<double> areas;            // signed 2D areas of rings
};

// nodes  #N by 3 embedded node positions
FaceGeometry face_geometry(const LayoutGraph& graph, const ShapeSpace& space,
                           const RowMatrixX3d& nodes, int patch);

}  // namespace polycube::detail
