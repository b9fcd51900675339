// TetMesh: a tetrahedral mesh of a closed surface's interior (paper Sec. 6.3, step 2), by
// TetGen with the surface triangles kept exactly as its boundary (no Steiner points on it), so
// that every boundary vertex has its place on the polycube mesh. Interior edges and faces whose
// vertices all lie on the surface are split: the volume map pins the surface onto planar faces,
// where such a simplex could lie flat (or outside) whatever the interior vertices do.
#pragma once

#include "polycube/quad_mesh.h"  // RowMatrixX4i

namespace polycube {

struct TetMeshOptions {
  double radius_edge = 1.5;  // TetGen q: bound on circumradius / shortest edge
  double max_volume = 0;     // TetGen a, input units; 0: a regular tetrahedron on the mean
                             // surface edge length (interior as fine as the surface)
  bool split_surface_simplices = true;  // the splits above; off only to see why they are needed
};

struct TetMesh {
  RowMatrixX3d V;    // #V by 3: rows [0, boundary) are the surface's vertices in its order,
                     // then TetGen's interior points and the split points
  RowMatrixX4i T;    // #T by 4, positive: (V1 - V0) . ((V2 - V0) x (V3 - V0)) > 0
  int boundary = 0;  // surface vertices
  int split_edges = 0, split_faces = 0;
};

struct TetMeshResult {
  TetMesh mesh;
  Report report;  // InvalidArgument for bad options or when TetGen fails (with its message)
};

// V #V by 3, F #F by 3 a closed, oriented (counter-clockwise from outside), non-self-
// intersecting triangle mesh; every vertex is used.
TetMeshResult tetrahedralize(const RowMatrixX3d& V, const RowMatrixX3i& F,
                             const TetMeshOptions& options = {});

}  // namespace polycube
