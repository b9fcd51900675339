// Splits every chord of a patch: an edge inside a patch whose two ends lie on seams. Its image
// would be a fixed segment, degenerate when both ends are on one straight polycube edge (or all
// three corners of a triangle are) and outside the face across a reflex corner or a hole.
// Afterwards every triangle has a free vertex and, on a rectangle, no edge joins two boundary
// vertices: the condition of Floater's theorem for a bijective Tutte map. Internal to
// Parameterization.
#pragma once

#include "polycube/types.h"

#include <vector>

namespace polycube::detail {

struct SplitMesh {
  RowMatrixX3d V;               // #V' by 3: the input's rows, then one midpoint per chord
  RowMatrixX3i F;               // #F' by 3, same orientation; input triangle ids kept
  Eigen::VectorXi face_patch;   // #F'
  Eigen::VectorXi parent_face;  // #F'
};

// V #V by 3, F #F by 3, face_patch #F, on_seam #V flags of the vertices on arcs.
SplitMesh split_chords(const RowMatrixX3d& V, const RowMatrixX3i& F,
                       const Eigen::VectorXi& face_patch, const std::vector<char>& on_seam);

}  // namespace polycube::detail
