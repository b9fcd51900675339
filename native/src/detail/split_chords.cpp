#include "detail/split_chords.h"

#include "detail/mesh_topology.h"

#include <Eigen/Geometry>

#include <cmath>
#include <cstdint>
#include <unordered_map>

namespace polycube::detail {

namespace {

std::uint64_t key(int a, int b) { return (std::uint64_t(std::uint32_t(a)) << 32) | std::uint32_t(b); }

// Triangles and the directed seam-to-seam edges they hold, kept current while splitting.
// The arrays are sized for all splits up front; next_vertex / next_face are the first free rows.
struct Splitter {
  SplitMesh& m;
  std::unordered_map<std::uint64_t, int> edge_face;  // a->b (both on seams) -> triangle
  int next_vertex = 0, next_face = 0;

  // Triangle f = (x, y, z) with x->y the chord becomes (x, m, z) and a new (m, y, z).
  void split_side(int f, int x, int y, int mid) {
    int i = 0;
    while (m.F(f, i) != x) ++i;
    const int z = m.F(f, (i + 2) % 3);
    const int g = next_face++;
    m.F.row(f) << x, mid, z;
    m.F.row(g) << mid, y, z;
    m.face_patch[g] = m.face_patch[f];
    m.parent_face[g] = m.parent_face[f];
    auto it = edge_face.find(key(y, z));
    if (it != edge_face.end()) it->second = g;
  }

  void split(int a, int b) {
    const int mid = next_vertex++;
    m.V.row(mid) = 0.5 * (m.V.row(a) + m.V.row(b));
    const int fab = edge_face.at(key(a, b)), fba = edge_face.at(key(b, a));
    edge_face.erase(key(a, b));
    edge_face.erase(key(b, a));
    split_side(fab, a, b, mid);
    split_side(fba, b, a, mid);
  }
};

}  // namespace

SplitMesh split_chords(const RowMatrixX3d& V, const RowMatrixX3i& F,
                       const Eigen::VectorXi& face_patch, const std::vector<char>& on_seam) {
  SplitMesh m;
  const MeshTopology topo = build_topology(F, int(V.rows()));
  Splitter s{m, {}, int(V.rows()), int(F.rows())};
  std::vector<std::pair<int, int>> chords;
  for (int h = 0; h < 3 * int(F.rows()); ++h) {
    const int a = topo.from(h), b = topo.to(h);
    if (!on_seam[a] || !on_seam[b]) continue;
    s.edge_face[key(a, b)] = MeshTopology::face(h);
    // Both sides in one patch: not a seam edge (arcs have two different patches).
    const int t = topo.twin[h];
    if (a < b && face_patch[MeshTopology::face(h)] == face_patch[MeshTopology::face(t)])
      chords.emplace_back(a, b);
  }
  const Eigen::Index n = Eigen::Index(chords.size());
  m.V.resize(V.rows() + n, 3);
  m.V.topRows(V.rows()) = V;
  m.F.resize(F.rows() + 2 * n, 3);
  m.F.topRows(F.rows()) = F;
  m.face_patch.resize(F.rows() + 2 * n);
  m.face_patch.head(F.rows()) = face_patch;
  m.parent_face.resize(F.rows() + 2 * n);
  m.parent_face.head(F.rows()) = Eigen::VectorXi::LinSpaced(F.rows(), 0, int(F.rows()) - 1);
  // Midpoints are off the seams, so no split makes a new chord.
  for (const auto& [a, b] : chords) s.split(a, b);
  return m;
}

namespace {

// Whether some point lies strictly left of every edge a -> b (seen from n). A nonempty
// intersection of the open half-planes holds a point a step inside both lines at one of its
// corners or, with parallel lines only, a step inside one of them.
bool left_of_all(const std::vector<std::pair<Eigen::Vector3d, Eigen::Vector3d>>& edges,
                 const Eigen::Vector3d& n) {
  std::vector<Eigen::Vector3d> w;  // unit normals into each half-plane
  for (const auto& [a, b] : edges) w.push_back(n.cross(b - a).normalized());
  const double step = 1e-6 * (edges[0].second - edges[0].first).norm();
  auto inside = [&](const Eigen::Vector3d& x) {
    for (size_t k = 0; k < edges.size(); ++k)
      if (w[k].dot(x - edges[k].first) <= 0) return false;
    return true;
  };
  for (size_t i = 0; i < edges.size(); ++i) {
    if (inside(0.5 * (edges[i].first + edges[i].second) + step * w[i])) return true;
    for (size_t j = i + 1; j < edges.size(); ++j) {
      // The lines' crossing in the plane: a_i + s d_i with w_j . (x - a_j) = 0.
      const Eigen::Vector3d d = edges[i].second - edges[i].first;
      const double den = w[j].dot(d);
      if (std::abs(den) < 1e-12 * d.norm()) continue;
      const Eigen::Vector3d x = edges[i].first + (w[j].dot(edges[j].first - edges[i].first) / den) * d;
      if (inside(x + step * (w[i] + w[j]))) return true;
    }
  }
  return false;
}

// One pass of split_boxed_in_vertices; false when nothing needed splitting.
bool split_boxed_in_once(SplitMesh& m, std::vector<char>& on_seam, const RowMatrixX3d& X,
                         const RowMatrixX3d& normals) {
  // Seam edges a -> b, patch on the left: after split_chords every edge of a patch's triangle
  // between two seam vertices is one. Per free vertex its patch and seam neighbours.
  std::unordered_map<std::uint64_t, int> next, prev;  // key(patch, a) -> b, key(patch, b) -> a
  std::unordered_map<int, std::vector<int>> seam_neighbours;
  std::unordered_map<int, int> patch;
  for (int f = 0; f < m.F.rows(); ++f)
    for (int i = 0; i < 3; ++i) {
      const int a = m.F(f, i), b = m.F(f, (i + 1) % 3), q = m.face_patch[f];
      if (on_seam[a] && on_seam[b]) next[key(q, a)] = b, prev[key(q, b)] = a;
      if (on_seam[a] && !on_seam[b]) seam_neighbours[b].push_back(a), patch[b] = q;
    }
  std::unordered_map<std::uint64_t, int> spoke_face;
  std::vector<std::pair<int, int>> spokes;
  auto add = [&](int v, int c) {
    if (!spoke_face.count(key(v, c))) spoke_face[key(v, c)] = spoke_face[key(c, v)] = -1, spokes.emplace_back(v, c);
  };
  for (const auto& [v, seam] : seam_neighbours) {
    const int q = patch.at(v);
    const Eigen::Vector3d n = normals.row(q).transpose();
    // An edge from v to a seam vertex c runs into the face's angle at c: where that is convex
    // (or straight), left of both of c's seam edges p -> c -> q.
    std::vector<std::pair<Eigen::Vector3d, Eigen::Vector3d>> lines;
    std::vector<int> convex;
    for (int c : seam) {
      const auto p = prev.find(key(q, c)), r = next.find(key(q, c));
      if (p == prev.end() || r == next.end()) continue;
      const Eigen::Vector3d a = X.row(p->second).transpose(), x = X.row(c).transpose(), b = X.row(r->second).transpose();
      if ((x - a).cross(b - x).dot(n) < 0) continue;  // reflex: no half-plane
      lines.emplace_back(a, x), lines.emplace_back(x, b), convex.push_back(c);
    }
    // No position for v (both walls of a notch one triangle wide): split its spokes to those
    // seam vertices, so that each midpoint has one of them.
    if (convex.size() < 2 || left_of_all(lines, n)) continue;
    for (int c : convex) add(v, c);
  }
  if (spokes.empty()) return false;
  for (int f = 0; f < m.F.rows(); ++f)
    for (int i = 0; i < 3; ++i) {
      const auto it = spoke_face.find(key(m.F(f, i), m.F(f, (i + 1) % 3)));
      if (it != spoke_face.end()) it->second = f;
    }
  const Eigen::Index nv = m.V.rows(), nf = m.F.rows(), n = Eigen::Index(spokes.size());
  m.V.conservativeResize(nv + n, 3);
  m.F.conservativeResize(nf + 2 * n, 3);
  m.face_patch.conservativeResize(nf + 2 * n);
  m.parent_face.conservativeResize(nf + 2 * n);
  on_seam.resize(nv + n, 0);
  Splitter s{m, std::move(spoke_face), int(nv), int(nf)};
  for (const auto& [v, c] : spokes) s.split(v, c);
  return true;
}

}  // namespace

void split_boxed_in_vertices(SplitMesh& m, std::vector<char>& on_seam, const RowMatrixX3d& X,
                             const RowMatrixX3d& normals) {
  // Midpoints see at most the edges at one corner, so a second pass rarely finds any.
  for (int pass = 0; pass < 4 && split_boxed_in_once(m, on_seam, X, normals); ++pass) {}
}

}  // namespace polycube::detail
