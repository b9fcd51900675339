#include "polycube/shape_space.h"

#include "split_graph.h"

#include <SuiteSparseQR.hpp>

#include <sstream>

namespace polycube {

using detail::HalfArc;

namespace {

// ---------------------------------------------------------------------------------------------
// Offsets
// ---------------------------------------------------------------------------------------------

// Each node has one patch per normal axis (Def. 3.1 with a valid coloring).
RowMatrixX3i patches_by_axis(const LayoutGraph& graph, const Coloring& coloring) {
  RowMatrixX3i node_patch(graph.num_nodes(), 3);
  for (int n = 0; n < graph.num_nodes(); ++n) {
    int mask = 0;
    for (int p : graph.node_patches[n]) {
      const int a = coloring.patch_axis[p];
      node_patch(n, a) = p;
      mask |= 1 << a;
    }
    POLYCUBE_REQUIRE(mask == 7, "node " + std::to_string(n) +
                                       " does not meet one patch of each normal axis");
  }
  return node_patch;
}

// Gauge: the lowest-id patch of each axis; the others are the basis, in increasing id order.
void choose_basis(ShapeSpace& s) {
  s.gauge = {-1, -1, -1};
  s.patch_basis = Eigen::VectorXi::Constant(s.num_patches(), -1);
  for (int p = 0; p < s.num_patches(); ++p) {
    int& g = s.gauge[s.patch_axis[p]];
    if (g < 0) {
      g = p;
      continue;
    }
    s.patch_basis[p] = int(s.free_patches.size());
    s.free_patches.push_back(p);
  }
  for (int g : s.gauge) POLYCUBE_REQUIRE(g >= 0, "an axis has no patch");
}

Error forced_zero_arc(const LayoutGraph& graph, int a, int axis, int patch) {
  static const char* names = "xyz";
  std::ostringstream msg;
  msg << "arc " << a << " (axis " << names[axis] << ") starts and ends on patch " << patch
      << ", so its length is always 0";
  Error e{ErrorCode::ForcedZeroArc, msg.str(), graph.arcs[a].vertices, {}, {}, {patch}, {a}};
  for (size_t i = 1; i < e.vertices.size(); ++i)
    e.edges.emplace_back(e.vertices[i - 1], e.vertices[i]);
  return e;
}

void require_size(Eigen::Index got, Eigen::Index want, const char* what) {
  POLYCUBE_REQUIRE(got == want, std::string(what) + " has length " + std::to_string(got) +
                                       ", expected " + std::to_string(want));
}

// ---------------------------------------------------------------------------------------------
// W system
// ---------------------------------------------------------------------------------------------

using Triplets = std::vector<Eigen::Triplet<double>>;

// One row per listed axis: sum of dir * L over the chain's arcs of that axis.
void add_chain_rows(const detail::SplitGraph& g, const std::vector<HalfArc>& chain,
                    const std::vector<int>& axes, int& row, Triplets& t) {
  for (int axis : axes) {
    for (const HalfArc& h : chain)
      if (g.arc_axis[h.arc] == axis) t.emplace_back(row, h.arc, double(h.dir));
    ++row;
  }
}

// L'(a) = offset of v's patch of a's axis - offset of u's.
Eigen::SparseMatrix<double> lengths_from_offsets(const detail::SplitGraph& g, int num_patches) {
  Triplets t;
  for (int a = 0; a < g.num_arcs(); ++a) {
    const int pu = g.node_patch(g.arc_nodes[a][0], g.arc_axis[a]);
    const int pv = g.node_patch(g.arc_nodes[a][1], g.arc_axis[a]);
    if (pu == pv) continue;
    t.emplace_back(a, pv, 1.0);
    t.emplace_back(a, pu, -1.0);
  }
  Eigen::SparseMatrix<double> M(g.num_arcs(), num_patches);
  M.setFromTriplets(t.begin(), t.end());
  return M;
}

}  // namespace

// ---------------------------------------------------------------------------------------------
// ShapeSpace
// ---------------------------------------------------------------------------------------------

RowMatrixX3d ShapeSpace::evaluate_offsets(const Eigen::VectorXd& offsets) const {
  require_size(offsets.size(), num_patches(), "offsets");
  RowMatrixX3d X(node_patch.rows(), 3);
  for (Eigen::Index n = 0; n < node_patch.rows(); ++n)
    for (int a = 0; a < 3; ++a) X(n, a) = offsets[node_patch(n, a)];
  return X;
}

RowMatrixX3d ShapeSpace::evaluate(const Eigen::VectorXd& base,
                                  const Eigen::VectorXd& coefficients) const {
  require_size(base.size(), num_patches(), "base offsets");
  require_size(coefficients.size(), dimension(), "coefficients");
  RowMatrixX3d X(node_patch.rows(), 3);
  for (Eigen::Index n = 0; n < node_patch.rows(); ++n)
    for (int a = 0; a < 3; ++a) {
      const int p = node_patch(n, a), i = patch_basis[p];
      X(n, a) = base[p] + (i >= 0 ? coefficients[i] : 0.0);
    }
  return X;
}

Eigen::VectorXd ShapeSpace::offsets(const Eigen::VectorXd& base,
                                    const Eigen::VectorXd& coefficients) const {
  require_size(base.size(), num_patches(), "base offsets");
  require_size(coefficients.size(), dimension(), "coefficients");
  Eigen::VectorXd o = base;
  for (int i = 0; i < dimension(); ++i) o[free_patches[i]] += coefficients[i];
  return o;
}

Eigen::VectorXd ShapeSpace::arc_lengths(const LayoutGraph& graph,
                                        const Eigen::VectorXd& offsets) const {
  require_size(offsets.size(), num_patches(), "offsets");
  Eigen::VectorXd L(graph.num_arcs());
  for (int a = 0; a < graph.num_arcs(); ++a) {
    const Arc& arc = graph.arcs[a];
    L[a] = offsets[node_patch(arc.v, arc_axis[a])] - offsets[node_patch(arc.u, arc_axis[a])];
  }
  return L;
}

ShapeSpaceResult build_shape_space(const LayoutGraph& graph, const Coloring& coloring) {
  POLYCUBE_REQUIRE(int(coloring.arc_axis.size()) == graph.num_arcs() &&
                          int(coloring.patch_axis.size()) == graph.num_patches(),
                      "coloring does not match the graph");
  ShapeSpaceResult result;
  ShapeSpace& s = result.space;
  s.node_patch = patches_by_axis(graph, coloring);
  s.arc_axis = coloring.arc_axis;
  s.patch_axis = coloring.patch_axis;
  choose_basis(s);
  for (int a = 0; a < graph.num_arcs(); ++a) {
    const int axis = s.arc_axis[a];
    const int pu = s.node_patch(graph.arcs[a].u, axis), pv = s.node_patch(graph.arcs[a].v, axis);
    if (pu == pv) result.report.add(forced_zero_arc(graph, a, axis, pu));
  }
  return result;
}

WSystem build_w_system(const LayoutGraph& graph, const Coloring& coloring,
                       const ShapeSpace& space) {
  const detail::SplitGraph g = detail::split_inner_loops(graph, coloring, space.node_patch);
  const auto loops = detail::homology_loops(g);
  Triplets t;
  int row = 0;
  for (int f = 0; f < g.num_faces(); ++f) {  // Eq. 3, on the two in-plane axes
    const int normal = coloring.patch_axis[g.face_patch[f]];
    add_chain_rows(g, g.faces[f], {(normal + 1) % 3, (normal + 2) % 3}, row, t);
  }
  for (const auto& loop : loops) add_chain_rows(g, loop, {0, 1, 2}, row, t);  // Eq. 4
  WSystem w;
  w.W.resize(row, g.num_arcs());
  w.W.setFromTriplets(t.begin(), t.end());
  w.offsets_to_lengths = lengths_from_offsets(g, space.num_patches());
  w.num_arcs = g.num_arcs();
  w.num_nodes = g.num_nodes();
  w.num_patches = g.num_faces();
  w.homology_loops = int(loops.size());
  return w;
}

// ---------------------------------------------------------------------------------------------
// Rank
// ---------------------------------------------------------------------------------------------

int sparse_rank(const Eigen::SparseMatrix<double>& A) {
  if (A.rows() == 0 || A.cols() == 0) return 0;
  // rank(A) = rank(A^T); SPQR is much faster on the tall orientation (15x on the W of 10,000
  // patches), whose fronts stay small.
  Eigen::SparseMatrix<double, Eigen::ColMajor, SuiteSparse_long> a;
  if (A.rows() >= A.cols())
    a = A;
  else
    a = A.transpose();
  a.makeCompressed();
  cholmod_common cc;
  cholmod_l_start(&cc);
  cholmod_sparse view{};
  view.nrow = size_t(a.rows());
  view.ncol = size_t(a.cols());
  view.nzmax = size_t(a.nonZeros());
  view.p = a.outerIndexPtr();
  view.i = a.innerIndexPtr();
  view.x = a.valuePtr();
  view.stype = 0;
  view.itype = CHOLMOD_LONG;
  view.xtype = CHOLMOD_REAL;
  view.dtype = CHOLMOD_DOUBLE;
  view.sorted = 1;
  view.packed = 1;
  cholmod_sparse* R = nullptr;
  SuiteSparse_long* E = nullptr;
  // R and the column permutation only (no Q): the rank estimate is all we need.
  const SuiteSparse_long rank =
      SuiteSparseQR<double>(SPQR_ORDERING_DEFAULT, SPQR_DEFAULT_TOL, 0, &view, &R, &E, &cc);
  cholmod_l_free_sparse(&R, &cc);
  if (E) cholmod_l_free(size_t(a.cols()), sizeof(SuiteSparse_long), E, &cc);
  const int status = cc.status;
  cholmod_l_finish(&cc);
  POLYCUBE_REQUIRE(status >= CHOLMOD_OK && rank >= 0, "SuiteSparseQR failed");
  return int(rank);
}

}  // namespace polycube
