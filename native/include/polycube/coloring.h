// Coloring: an axis per arc and a normal axis per patch (paper Sec. 4.1, Alg. 1).
#pragma once

#include "polycube/layout_graph.h"

#include <array>

namespace polycube {

struct Coloring {
  std::vector<int> arc_axis;    // #A in {0,1,2} = {x,y,z}
  std::vector<int> patch_axis;  // #P normal axis; the arcs of a patch use the other two
};

struct ColoringOptions {
  // The colour permutation applied to the result: axis a becomes permutation[a].
  std::array<int, 3> permutation = {0, 1, 2};
};

struct ColoringResult {
  Coloring coloring;
  Report report;  // ColoringConflict / ForcedZeroArc with the patches and arcs involved
};

// Breadth-first colorization over patches. Where the graph leaves a choice (a patch that meets
// coloured patches only through an inner loop), it is decided by the patches' mean normals,
// hence V and F. Valid on any genus and with inner loops.
ColoringResult color_arcs(const LayoutGraph& graph, const RowMatrixX3d& V,
                          const RowMatrixX3i& F, const ColoringOptions& options = {});

// Relabel axes: axis a becomes permutation[a]. One of the six colour permutations.
Coloring permute(const Coloring& coloring, const std::array<int, 3>& permutation);

// Checks the invariants: three distinct axes at every node, each patch's arcs avoid its normal
// axis and alternate around every loop, each arc's axis differs from both sides' normals.
Report check_coloring(const LayoutGraph& graph, const Coloring& coloring);

// The six permutations of {0,1,2}, identity first.
const std::array<std::array<int, 3>, 6>& axis_permutations();

}  // namespace polycube
