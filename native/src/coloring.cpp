#include "polycube/coloring.h"

#include <Eigen/Eigenvalues>

#include <deque>
#include <sstream>

namespace polycube {

namespace {

// Patches meeting at a node need three different normal axes; a patch's arcs then take the
// other two axes, alternating around every loop (two arcs meeting at a node always differ).
struct Propagation {
  const LayoutGraph& g;
  std::vector<int> axis;              // #P, -1 = not yet coloured
  std::vector<std::vector<int>> patch_nodes;
  std::deque<int> queue;              // nodes to re-examine
  int conflict_node = -1;

  explicit Propagation(const LayoutGraph& graph) : g(graph), axis(graph.num_patches(), -1) {
    patch_nodes.resize(g.num_patches());
    for (int n = 0; n < g.num_nodes(); ++n)
      for (int p : g.node_patches[n]) patch_nodes[p].push_back(n);
  }

  void assign(int p, int a) {
    axis[p] = a;
    for (int n : patch_nodes[p]) queue.push_back(n);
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
};

// Direction of each axis estimated from the patches coloured so far (principal direction of
// their area-weighted normals), to decide the choices the graph leaves open.
Eigen::Matrix3d axis_directions(const std::vector<int>& axis, const RowMatrixX3d& normals,
                                const Eigen::VectorXd& areas) {
  Eigen::Matrix3d D = Eigen::Matrix3d::Zero();
  for (int a = 0; a < 3; ++a) {
    Eigen::Matrix3d M = Eigen::Matrix3d::Zero();
    for (size_t p = 0; p < axis.size(); ++p)
      if (axis[p] == a) M += areas[p] * normals.row(p).transpose() * normals.row(p);
    Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(M);
    D.col(a) = es.eigenvectors().col(2);
  }
  return D;
}

// An uncoloured patch next to a coloured one through an arc, with the axes it may take.
bool pick_open_patch(const LayoutGraph& g, const std::vector<int>& axis, int& patch, int& forbidden) {
  for (const Arc& arc : g.arcs) {
    const int l = arc.left, r = arc.right;
    if ((axis[l] < 0) == (axis[r] < 0)) continue;
    patch = axis[l] < 0 ? l : r;
    forbidden = axis[l] < 0 ? axis[r] : axis[l];
    return true;
  }
  return false;
}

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
  ColoringResult result;
  const RowMatrixX3d A = triangle_area_vectors(V, F);
  const RowMatrixX3d normals = patch_mean_normals(g, A);
  Eigen::VectorXd areas = Eigen::VectorXd::Zero(g.num_patches());
  for (int f = 0; f < F.rows(); ++f) areas[g.face_patch[f]] += 0.5 * A.row(f).norm();

  // Free choices are decided by the normals; on a conflict the latest unflipped choice is
  // flipped and propagation restarts (the graph rarely leaves more than a few choices).
  std::vector<char> flips;
  for (int attempt = 0; attempt < 64; ++attempt) {
    Propagation prop(g);
    if (g.num_nodes() == 0) break;
    const auto& root = g.node_patches[0];
    for (int i = 0; i < 3; ++i) prop.assign(root[i], i);
    size_t choice = 0;
    bool ok = prop.run();
    int patch = -1, forbidden = -1;
    while (ok && pick_open_patch(g, prop.axis, patch, forbidden)) {
      const Eigen::Matrix3d D = axis_directions(prop.axis, normals, areas);
      const int b = (forbidden + 1) % 3, c = (forbidden + 2) % 3;
      const Eigen::Vector3d n = normals.row(patch).transpose();
      int pick = std::abs(n.dot(D.col(b))) >= std::abs(n.dot(D.col(c))) ? b : c;
      if (choice == flips.size()) flips.push_back(0);
      if (flips[choice++]) pick = pick == b ? c : b;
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
