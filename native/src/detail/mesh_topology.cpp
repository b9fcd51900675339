#include "detail/mesh_topology.h"

#include <tbb/parallel_for.h>

#include <algorithm>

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
  // The targets in the same order, so that matching scans contiguous ids instead of F.
  std::vector<int> out_to(nh);
  tbb::parallel_for(0, nh, [&](int k) { out_to[k] = t.to(t.out_he[k]); });
  // A twin exists only for a manifold, consistently oriented edge: one a->b and one b->a.
  // Each half-edge decides its own twin, so the vertices are independent.
  t.twin.assign(nh, -1);
  tbb::parallel_for(0, num_vertices, [&](int a) {
    const int* first = out_to.data() + t.out_start[a];
    const int* last = out_to.data() + t.out_start[a + 1];
    for (const int* k = first; k != last; ++k) {
      const int b = *k;
      if (std::count(first, last, b) != 1) continue;
      int twin = -1, ba = 0;
      for (int j = t.out_start[b]; j < t.out_start[b + 1]; ++j)
        if (out_to[j] == a) twin = t.out_he[j], ++ba;
      if (ba == 1) t.twin[t.out_he[k - out_to.data()]] = twin;
    }
  });
  return t;
}

}  // namespace polycube::detail
