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
  RowMatrixX3d V;               // #V' by 3: the input's rows, then one midpoint per split edge
  RowMatrixX3i F;               // #F' by 3, same orientation; input triangle ids kept
  Eigen::VectorXi face_patch;   // #F'
  Eigen::VectorXi parent_face;  // #F'
};

// V #V by 3, F #F by 3, face_patch #F, on_seam #V flags of the vertices on arcs.
SplitMesh split_chords(const RowMatrixX3d& V, const RowMatrixX3i& F,
                       const Eigen::VectorXi& face_patch, const std::vector<char>& on_seam);

// Then splits the edges that leave a free vertex no place on the face. An edge from a free
// vertex to a seam vertex c must run into the face's angle at c; at convex corners and along
// edges that is the left side of both seam edges at c, and where the polycube narrows what the
// mesh spans (a notch one triangle wide, its two walls both neighbours of one vertex) no point
// is left of all of them: those spokes are split, one seam vertex per midpoint. Repeated while
// anything splits (a few passes at most). on_seam #V' flags, grown with the midpoints (off the
// seams); X by 3 the seam vertices' positions on the polycube (the input's rows suffice);
// normals #P by 3 the faces' outward normals.
void split_boxed_in_vertices(SplitMesh& m, std::vector<char>& on_seam, const RowMatrixX3d& X,
                             const RowMatrixX3d& normals);

}  // namespace polycube::detail
