#include "detail/mesh_topology.h"

namespace polycube::detail {

int MeshTopology::count(int a, int b) const {
  int n = 0;
  for (int k = out_start[a]; k < out_start[a + 1]; ++k) n += to(out_he[k]) == b;
  return n;
}

int MeshTopology::find(int a, int b) const {
  for (int k = out_start[a]; k < out_start[a + 1]; ++k)
    if (to(out_he[k]) == b) return out_he[k];
  return -1;
}

MeshTopology build_topology(const RowMatrixX3i& F, int num_vertices) {
  MeshTopology t;
  t.F = &F;
  t.num_vertices = num_vertices;
  const int nh = int(F.rows()) * 3;
  t.out_start.assign(num_vertices + 1, 0);
  for (int h = 0; h < nh; ++h) ++t.out_start[t.from(h) + 1];
  for (int v = 0; v < num_vertices; ++v) t.out_start[v + 1] += t.out_start[v];
  t.out_he.resize(nh);
  std::vector<int> fill(t.out_start.begin(), t.out_start.end() - 1);
  for (int h = 0; h < nh; ++h) t.out_he[fill[t.from(h)]++] = h;
  // A twin exists only for a manifold, consistently oriented edge: one a->b and one b->a.
  t.twin.assign(nh, -1);
  for (int h = 0; h < nh; ++h) {
    if (t.twin[h] >= 0) continue;  // set from its partner
    const int a = t.from(h), b = t.to(h);
    if (t.count(b, a) == 1 && t.count(a, b) == 1) {
      const int g = t.find(b, a);
      t.twin[h] = g;
      t.twin[g] = h;
    }
  }
  return t;
}

}  // namespace polycube::detail
