// Polycube: the polyhedron of an embedding (node positions, faces with holes, curvature) and
// its validity report (zero arcs, crossing arcs, touching or penetrating faces; Sec. 5.2).
#pragma once

#include "polycube/shape_space.h"

namespace polycube {

struct PolycubeFace {
  int patch = -1;
  int axis = 0;   // normal axis
  int sign = 1;   // outward normal = sign * e_axis
  // Node ids per loop, loops[0] outer; every loop counter-clockwise seen from outside with the
  // face on its left (so holes run clockwise in the face's 2D frame).
  std::vector<std::vector<int>> loops;
  // Hole-free simple polygons (node ids, counter-clockwise from outside) covering the face
  // exactly, made without new vertices.
  std::vector<std::vector<int>> polygons;
};

struct Polycube {
  RowMatrixX3d nodes;               // #N by 3, local frame
  std::vector<PolycubeFace> faces;  // #P, faces[p].patch == p
  Eigen::VectorXd arc_lengths;      // #A signed lengths
  std::vector<int> curvature;       // #N Gaussian curvature in units of pi/2: +1 or -1
  std::vector<int> predetermined;   // #N curvature fixed by the graph (Sec. 3.2), 0 if not
};

struct ValidityOptions {
  double min_length = 0.01;  // |L| below this is a zero-length arc (local units)
  // The embedding's own minimums (Embedding::validity, EmbeddingOptions::min_length_floor),
  // each capped by min_length; empty: min_length everywhere. Arc a is zero below
  // arc_min_lengths[a]; coplanar faces p, q touch closer than min(patch_gaps[p], patch_gaps[q]).
  std::vector<double> arc_min_lengths;  // #A
  std::vector<double> patch_gaps;       // #P
};

struct Validity {
  bool valid = true;
  std::vector<int> zero_arcs;                        // arcs below their minimum |L|
  std::vector<std::pair<int, int>> touching_faces;   // non-adjacent patches that touch or cross
  std::vector<int> bad_faces;                        // patches whose loops cross or misnest
  Report report;                                     // the same, as errors with codes
};

// Build the polyhedron. Face orientation comes from the graph's loops; polygons from a
// decomposition of each face (with holes) into hole-free polygons.
Polycube build_polycube(const LayoutGraph& graph, const ShapeSpace& space,
                        const Eigen::VectorXd& offsets);

// Works for any offsets (sliders can leave the valid region). O((|P| + pairs) log |P|).
Validity check_validity(const LayoutGraph& graph, const ShapeSpace& space,
                        const Eigen::VectorXd& offsets, const ValidityOptions& options = {});

// Sec. 3.2: +1 where all three patches at the node are single 4-arc loops, -1 on a 4-arc inner
// loop, 0 elsewhere. (The paper's claim for 4-arc outer loops does not hold in general.)
std::vector<int> predetermined_curvature(const LayoutGraph& graph);

}  // namespace polycube
