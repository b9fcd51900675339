// LayoutGraph: nodes, arcs and patches of a polycube graph drawn as seams on a closed
// triangle mesh (paper Sec. 3.1, Def. 3.1), with validation of mesh and graph.
#pragma once

#include "polycube/types.h"

#include <array>
#include <optional>
#include <vector>

namespace polycube {

// A closed chain of arcs bounding a patch, oriented so that the patch lies on its left when
// seen from outside (the side the triangles' counter-clockwise winding faces).
struct Loop {
  std::vector<int> arcs;  // arc ids in traversal order
  std::vector<int> dirs;  // +1: arc traversed from its node u to v, -1: from v to u
  std::vector<int> nodes; // nodes[i] is the node where arcs[i] starts (in traversal direction)
};

// A seam chain between two nodes.
struct Arc {
  int u = -1, v = -1;        // node ids at the ends
  std::vector<int> vertices; // mesh vertex chain from node u's vertex to node v's vertex
  int left = -1;             // patch whose loop traverses the arc u -> v
  int right = -1;            // patch whose loop traverses it v -> u
};

struct Patch {
  std::vector<int> faces;  // triangle ids of F
  std::vector<Loop> loops; // loops[0] is the outer loop; the others are inner loops (holes)
  int valence() const;     // number of corner nodes over all loops
};

struct LayoutGraph {
  std::vector<int> nodes;      // #N mesh vertex id of each node
  std::vector<Arc> arcs;       // #A
  std::vector<Patch> patches;  // #P
  Eigen::VectorXi face_patch;  // #F patch id of each triangle
  // Around node n, counter-clockwise seen from outside: node_arcs[n][i] leaves n, and
  // node_patches[n][i] is the patch between node_arcs[n][i] and node_arcs[n][(i+1)%3].
  std::vector<std::array<int, 3>> node_arcs;
  std::vector<std::array<int, 3>> node_patches;
  int genus = 0;
  int inner_loops = 0;  // k: loops beyond the first, summed over patches
  // The input's triangles all faced inward: the graph is that of outward_faces(V, F), their
  // reversal. Set once the mesh checks pass, even when the graph's fail.
  bool reoriented = false;
  // Vertices of V in no triangle, ascending: ignored (they count neither in the genus nor in
  // the extent that scales the solve) and reported.
  std::vector<int> unreferenced;

  int num_nodes() const { return int(nodes.size()); }
  int num_arcs() const { return int(arcs.size()); }
  int num_patches() const { return int(patches.size()); }
  // Eq. 9: |A| = 3|P| - 3k - 6 + 6g.
  bool euler_check() const;
};

struct LayoutGraphOptions {
  int max_errors = 50;              // cap of the error list (the rest is counted)
  double degenerate_area = 1e-14;   // triangle area below this * bbox diagonal^2 is degenerate
};

struct LayoutGraphResult {
  LayoutGraph graph;  // meaningful only when report.ok()
  Report report;
};

// V  #V by 3 vertex positions
// F  #F by 3 triangle vertex ids, consistently oriented (outward, or all inward: reoriented)
// S  #S by 2 seam edges as vertex pairs (either order, duplicates ignored)
// Validates the mesh (closed, manifold, oriented, one component, finite, no degenerate
// triangles) and the graph (Def. 3.1 and the conditions of issue 2), reporting every problem.
LayoutGraphResult build_layout_graph(const RowMatrixX3d& V, const RowMatrixX3i& F,
                                     const RowMatrixX2i& S,
                                     const LayoutGraphOptions& options = {});

// Whether the triangles of a closed, consistently oriented surface all face inward (they
// enclose a negative volume).
bool faces_inward(const RowMatrixX3d& V, const RowMatrixX3i& F);
// F with every triangle reversed (a, b, c -> a, c, b) when faces_inward, else F: the one place
// the orientation is decided. Idempotent, so every stage that needs the triangles' sides
// (normals, loops, maps, quality) reads the input's F through it, and an inward mesh gives
// the outward one's results, its triangles reversed in every output.
RowMatrixX3i outward_faces(const RowMatrixX3d& V, const RowMatrixX3i& F);

// Bounding-box corners (lo, hi) of the rows of V (#V by 3) but `loose` (ascending, e.g.
// LayoutGraph::unreferenced): a vertex in no triangle must not stretch the extent that scales
// the solve.
std::pair<Eigen::RowVector3d, Eigen::RowVector3d> surface_box(const RowMatrixX3d& V,
                                                              const std::vector<int>& loose);

// What makes V (#V by 3) unusable whatever the triangles: NonFiniteCoordinate naming every
// vertex with a NaN or infinite coordinate (and the first one's coordinates), else
// CoordinateRange when the extent (bounding-box diagonal) exceeds double's range or is too small
// for the digits the coordinates have (below 1e-9 of the largest magnitude); nothing when V is
// fine. Any scale in between is: the stages compute at unit scale (detail/unit_scale.h).
std::optional<Error> bad_vertices(const RowMatrixX3d& V);

// Area-weighted mean unit normal of each patch's triangles, #P by 3 (mesh frame), outward
// (F is read through outward_faces).
RowMatrixX3d patch_mean_normals(const LayoutGraph& graph, const RowMatrixX3d& V,
                                const RowMatrixX3i& F);
// The same from triangle_area_vectors(V, outward_faces(V, F)) (#F by 3) when the caller has
// them already.
RowMatrixX3d patch_mean_normals(const LayoutGraph& graph, const RowMatrixX3d& area_vectors);

// Per-triangle area vector (unnormalized normal * 2), #F by 3. Counter-clockwise = outward.
RowMatrixX3d triangle_area_vectors(const RowMatrixX3d& V, const RowMatrixX3i& F);

}  // namespace polycube
