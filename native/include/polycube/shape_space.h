// ShapeSpace: all polycube embeddings of a coloured graph, as one offset per patch
// (DESIGN.md "The shape space in one paragraph"), and the paper's W·L = 0 system (Eqs. 3-5,
// Alg. 2, homology loops) kept as a cross-check of its dimension.
#pragma once

#include "polycube/coloring.h"

#include <Eigen/SparseCore>

namespace polycube {

// An x-normal patch has one x value for all of its corners: its offset. Node n sits at
// (offset[node_patch(n,0)], offset[node_patch(n,1)], offset[node_patch(n,2)]).
struct ShapeSpace {
  RowMatrixX3i node_patch;         // #N by 3: the patch of normal axis a at node n
  std::vector<int> arc_axis;       // #A (copy of the coloring)
  std::vector<int> patch_axis;     // #P
  std::array<int, 3> gauge{};      // one patch per axis whose offset only translates
  std::vector<int> free_patches;   // #D = |P|-3: basis vector i moves free_patches[i] by 1
  Eigen::VectorXi patch_basis;     // #P: index into free_patches, or -1 for gauge patches

  int dimension() const { return int(free_patches.size()); }
  int num_patches() const { return int(patch_axis.size()); }

  // offsets  #P patch offsets  ->  #N by 3 node positions
  RowMatrixX3d evaluate_offsets(const Eigen::VectorXd& offsets) const;
  // base #P offsets plus coefficients #D along the basis -> #N by 3 node positions
  RowMatrixX3d evaluate(const Eigen::VectorXd& base, const Eigen::VectorXd& coefficients) const;
  // base + sum_i c_i e_{free_patches[i]}, #P
  Eigen::VectorXd offsets(const Eigen::VectorXd& base, const Eigen::VectorXd& coefficients) const;
  // Signed arc lengths #A: L = offset(f_a(v)) - offset(f_a(u)) for the arc's axis a.
  Eigen::VectorXd arc_lengths(const LayoutGraph& graph, const Eigen::VectorXd& offsets) const;
};

struct ShapeSpaceResult {
  ShapeSpace space;
  Report report;  // ForcedZeroArc when an arc's two ends share their patch of its axis
};

ShapeSpaceResult build_shape_space(const LayoutGraph& graph, const Coloring& coloring);

// The paper's linear system on the graph G' of Alg. 2 (inner loops joined to their outer loop
// by virtual arcs splitting two outer arcs).
struct WSystem {
  Eigen::SparseMatrix<double> W;  // rows: Eq. 3 per patch of P' and axis, Eq. 4 per homology loop
                                  // and axis; columns: one signed length per arc of A'
  Eigen::SparseMatrix<double> offsets_to_lengths;  // #A' by #P: L' = M * offsets
  int num_arcs = 0;          // |A'|
  int num_nodes = 0;         // |N'|
  int num_patches = 0;       // |P'|
  int homology_loops = 0;    // 2g, from a tree-cotree decomposition of G'
};

WSystem build_w_system(const LayoutGraph& graph, const Coloring& coloring,
                       const ShapeSpace& space);

// Rank by SuiteSparseQR (rank-revealing, default tolerance), and nullity = cols - rank.
int sparse_rank(const Eigen::SparseMatrix<double>& A);
inline int nullity(const Eigen::SparseMatrix<double>& A) { return int(A.cols()) - sparse_rank(A); }

}  // namespace polycube
