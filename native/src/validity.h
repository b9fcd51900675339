// Face geometry of an embedding and the validity checks behind check_validity(), with the
// extra detail the Embedding stage's degeneracy loop needs. Internal to Polycube and Embedding;
// it reads LayoutGraph, ShapeSpace and Validity, so it stands beside the stage, not in detail/.
#pragma once

#include "detail/face_polygons.h"
#include "polycube/polycube.h"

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

// Two arcs of one face that cross or touch (the Fig. 19 degeneracy).
struct ArcContact {
  int patch = -1;
  int a = -1, b = -1;
};

struct ValidityDetail {
  Validity validity;
  std::vector<ArcContact> arc_contacts;
  std::vector<int> unnested_faces;  // faces without contacts whose loops do not nest
};

ValidityDetail check_validity_detail(const LayoutGraph& graph, const ShapeSpace& space,
                                     const Eigen::VectorXd& offsets,
                                     const ValidityOptions& options);

}  // namespace polycube::detail
