#include "polycube/coloring.h"

#include "detail/unit_scale.h"

#include <Eigen/Eigenvalues>

#include <array>
#include <deque>
#include <sstream>

namespace polycube {

namespace {

// Patches meeting at a node need three different normal axes; a patch's arcs then take the
// other two axes, alternating around every loop (two arcs meeting at a node always differ).
struct Propagation {
  const LayoutGraph& g;
  const RowMatrixX3d& normals;  // #P mean normals, for the choices the graph leaves open
  const Eigen::VectorXd& areas;  // #P
  std::vector<int> axis;         // #P, -1 = not yet coloured
  std::vector<std::vector<int>> patch_nodes, patch_arcs;
  std::deque<int> queue;         // nodes to re-examine
  std::vector<int> frontier;     // arcs beside a newly coloured patch
  std::array<Eigen::Matrix3d, 3> scatter;  // per axis: sum of area * n n^T of its patches
  int conflict_node = -1;

  Propagation(const LayoutGraph& graph, const RowMatrixX3d& n, const Eigen::VectorXd& a)
      : g(graph), normals(n), areas(a), axis(graph.num_patches(), -1) {
    patch_nodes.resize(g.num_patches());
    patch_arcs.resize(g.num_patches());
    for (int v = 0; v < g.num_nodes(); ++v)
      for (int p : g.node_patches[v]) patch_nodes[p].push_back(v);
    for (int e = 0; e < g.num_arcs(); ++e) {
      patch_arcs[g.arcs[e].left].push_back(e);
      patch_arcs[g.arcs[e].right].push_back(e);
    }
    scatter.fill(Eigen::Matrix3d::Zero());
  }

  void assign(int p, int a) {
    axis[p] = a;
    scatter[a] += areas[p] * normals.row(p).transpose() * normals.row(p);
    for (int n : patch_nodes[p]) queue.push_back(n);
    frontier.insert(frontier.end(), patch_arcs[p].begin(), patch_arcs[p].end());
  }

  // Forces the third patch of every node with two coloured ones; false on a conflict.
  bool run() {
    while (!queue.empty()) {
      const int n = queue.front();
      queue.pop_front();
      const auto& ps = g.node_patches[n];
      if (ps[0] == ps[1] || ps[1] == ps[2] || ps[0] == ps[2]) return conflict_node = n, false;
      int colored = 0, mask = 0, open = -1;
      for (int p : ps) {
        if (axis[p] < 0) { open = p; continue; }
        if (mask & (1 << axis[p])) return conflict_node = n, false;
        mask |= 1 << axis[p];
        ++colored;
      }
      if (colored == 2) assign(open, 3 - __builtin_ctz(mask) - (31 - __builtin_clz(mask)));
    }
    return true;
  }

  // An uncoloured patch next to a coloured one through an arc, and the coloured one's axis.
  bool pick_open_patch(int& patch, int& forbidden) {
    while (!frontier.empty()) {
      const Arc& arc = g.arcs[frontier.back()];
      frontier.pop_back();
      const int l = arc.left, r = arc.right;
      if ((axis[l] < 0) == (axis[r] < 0)) continue;
      patch = axis[l] < 0 ? l : r;
      forbidden = axis[l] < 0 ? axis[r] : axis[l];
      return true;
    }
    return false;
  }

  // Of the two axes other than `forbidden`, the one whose direction (the principal direction of
  // the normals coloured with it so far) is closest to the patch's normal.
  int closer_axis(int patch, int forbidden) const {
    const int b = (forbidden + 1) % 3, c = (forbidden + 2) % 3;
    auto along = [&](int a) {
      const Eigen::Vector3d d = Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(scatter[a]).eigenvectors().col(2);
      return std::abs(normals.row(patch).dot(d));
    };
    return along(b) >= along(c) ? b : c;
  }
};

Error conflict_error(const LayoutGraph& g, int node) {
  std::vector<int> verts = {g.nodes[node]}, faces;
  std::vector<int> patches(g.node_patches[node].begin(), g.node_patches[node].end());
  for (int p : patches) faces.insert(faces.end(), g.patches[p].faces.begin(), g.patches[p].faces.end());
  std::ostringstream s;
  s << "no axis labeling exists: at vertex " << g.nodes[node] << " patches " << patches[0]
    << ", " << patches[1] << ", " << patches[2]
    << " cannot take three different axes; change the arcs around it";
  return {ErrorCode::ColoringConflict, s.str(), verts, {}, faces, patches,
          std::vector<int>(g.node_arcs[node].begin(), g.node_arcs[node].end())};
}

}  // namespace

const std::array<std::array<int, 3>, 6>& axis_permutations() {
  static const std::array<std::array<int, 3>, 6> perms = {
      {{0, 1, 2}, {0, 2, 1}, {1, 0, 2}, {1, 2, 0}, {2, 0, 1}, {2, 1, 0}}};
  return perms;
}

Coloring permute(const Coloring& c, const std::array<int, 3>& perm) {
  Coloring out = c;
  for (int& a : out.arc_axis) a = perm[a];
  for (int& a : out.patch_axis) a = perm[a];
  return out;
}

Report check_coloring(const LayoutGraph& g, const Coloring& c) {
  Report report;
  for (int n = 0; n < g.num_nodes(); ++n) {
    int mask = 0;
    for (int a : g.node_arcs[n]) mask |= 1 << c.arc_axis[a];
    int pmask = 0;
    for (int p : g.node_patches[n]) pmask |= 1 << c.patch_axis[p];
    if (mask != 7 || pmask != 7) report.add(conflict_error(g, n));
  }
  for (int a = 0; a < g.num_arcs(); ++a) {
    const Arc& arc = g.arcs[a];
    const int axis = c.arc_axis[a];
    if (axis == c.patch_axis[arc.left] || axis == c.patch_axis[arc.right] ||
        c.patch_axis[arc.left] == c.patch_axis[arc.right])
      report.add({ErrorCode::ColoringConflict,
                  "arc " + std::to_string(a) + " has the axis of a patch beside it",
                  {}, {}, {}, {arc.left, arc.right}, {a}});
  }
  return report;
}

ColoringResult color_arcs(const LayoutGraph& g, const RowMatrixX3d& V, const RowMatrixX3i& F,
                          const ColoringOptions& options) {
  // At unit scale (the normals' squared norms overflow): the coloring holds no positions.
  if (const int k = detail::unit_exponent(V, F)) return color_arcs(g, detail::scaled(V, k), F, options);
  ColoringResult result;
  const RowMatrixX3d A = triangle_area_vectors(V, F);
  const RowMatrixX3d normals = patch_mean_normals(g, A);
  Eigen::VectorXd areas = Eigen::VectorXd::Zero(g.num_patches());
  for (int f = 0; f < F.rows(); ++f) areas[g.face_patch[f]] += 0.5 * A.row(f).norm();

  // Free choices are decided by the normals; on a conflict the latest unflipped choice is
  // flipped and propagation restarts (the graph rarely leaves more than a few choices).
  std::vector<char> flips;
  for (int attempt = 0; attempt < 64; ++attempt) {
    Propagation prop(g, normals, areas);
    if (g.num_nodes() == 0) break;
    const auto& root = g.node_patches[0];
    for (int i = 0; i < 3; ++i) prop.assign(root[i], i);
    size_t choice = 0;
    bool ok = prop.run();
    int patch = -1, forbidden = -1;
    while (ok && prop.pick_open_patch(patch, forbidden)) {
      int pick = prop.closer_axis(patch, forbidden);
      if (choice == flips.size()) flips.push_back(0);
      if (flips[choice++]) pick = 3 - forbidden - pick;
      prop.assign(patch, pick);
      ok = prop.run();
    }
    if (ok) {
      Coloring col;
      col.patch_axis = prop.axis;
      col.arc_axis.resize(g.num_arcs());
      for (int a = 0; a < g.num_arcs(); ++a)
        col.arc_axis[a] = 3 - col.patch_axis[g.arcs[a].left] - col.patch_axis[g.arcs[a].right];
      result.coloring = permute(col, options.permutation);
      result.report = check_coloring(g, result.coloring);
      return result;
    }
    flips.resize(choice);
    while (!flips.empty() && flips.back()) flips.pop_back();
    if (flips.empty()) {
      result.report.add(conflict_error(g, prop.conflict_node));
      return result;
    }
    flips.back() = 1;
  }
  result.report.add({ErrorCode::ColoringConflict, "no axis labeling found", {}, {}, {}, {}, {}});
  return result;
}

}  // namespace polycube
