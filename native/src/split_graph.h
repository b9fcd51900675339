// The graph G' of the paper's Alg. 2 (every patch cut into disks by virtual arcs) and its
// homology loops by tree-cotree decomposition: the combinatorics behind build_w_system. Internal
// to ShapeSpace; it reads LayoutGraph and Coloring, so it stands beside the stage, not in detail/.
#pragma once

#include "polycube/coloring.h"

#include "detail/require.h"

#include <array>
#include <string>
#include <vector>

namespace polycube::detail {

// One arc of a chain, traversed u -> v (dir +1) or v -> u (dir -1).
struct HalfArc {
  int arc;
  int dir;
};

struct SplitGraph {
  // #N' by 3: the patch of P whose offset is coordinate a of node n. Nodes 0..#N-1 are the
  // graph's nodes; virtual nodes follow.
  RowMatrixX3i node_patch;
  std::vector<std::array<int, 2>> arc_nodes;  // #A' (u, v); arcs 0..#A-1 are the first pieces
  std::vector<int> arc_axis;                  // #A'
  std::vector<std::vector<HalfArc>> faces;    // #P' disks, each a closed chain, disk on the left
  std::vector<int> face_patch;                // #P' the patch of P each disk is cut from

  int num_nodes() const { return int(node_patch.rows()); }
  int num_arcs() const { return int(arc_nodes.size()); }
  int num_faces() const { return int(faces.size()); }
};

// Alg. 2: each inner loop of a patch is joined to the outer loop by two virtual arcs.
// node_patch  #N by 3 as in ShapeSpace; it also places the virtual nodes.
SplitGraph split_inner_loops(const LayoutGraph& graph, const Coloring& coloring,
                             const RowMatrixX3i& node_patch);

// A homology basis of G' (2g closed chains): spanning tree of nodes, spanning tree of the dual
// on the remaining arcs, and one loop per leftover arc closed through the node tree.
std::vector<std::vector<HalfArc>> homology_loops(const SplitGraph& g);

}  // namespace polycube::detail
