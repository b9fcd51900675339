#include "detail/split_chords.h"

#include "detail/mesh_topology.h"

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

}  // namespace polycube::detail
