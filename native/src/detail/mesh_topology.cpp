#include "detail/mesh_topology.h"

#include <tbb/parallel_for.h>

#include <algorithm>
#include <tuple>
#include <utility>

namespace polycube::detail {

namespace {

// Positions in t.sorted_to of the half-edges a -> b.
std::pair<int, int> targets(const MeshTopology& t, int a, int b) {
  const auto first = t.sorted_to.begin() + t.out_start[a], last = t.sorted_to.begin() + t.out_start[a + 1];
  const auto [lo, hi] = std::equal_range(first, last, b);
  return {int(lo - t.sorted_to.begin()), int(hi - t.sorted_to.begin())};
}

}  // namespace

int MeshTopology::count(int a, int b) const {
  const auto [lo, hi] = targets(*this, a, b);
  return hi - lo;
}

int MeshTopology::find(int a, int b) const {
  const auto [lo, hi] = targets(*this, a, b);
  return lo < hi ? by_target[lo] : -1;
}

MeshTopology build_topology(const RowMatrixX3i& F, int num_vertices) {
  MeshTopology t;
  t.F = &F;
  t.num_vertices = num_vertices;
  const int nh = int(F.rows()) * 3;
  t.out_start.assign(num_vertices + 1, 0);
  const int* from = F.data();  // row-major: from[h] == t.from(h)
  for (int h = 0; h < nh; ++h) ++t.out_start[from[h] + 1];
  for (int v = 0; v < num_vertices; ++v) t.out_start[v + 1] += t.out_start[v];
  t.out_he.resize(nh);
  std::vector<int> fill(t.out_start.begin(), t.out_start.end() - 1);
  for (int h = 0; h < nh; ++h) t.out_he[fill[from[h]]++] = h;
  // Each group sorted by (target, h), with the targets read from F once, not at every
  // comparison.
  t.by_target.resize(nh);
  t.sorted_to.resize(nh);
  tbb::parallel_for(0, num_vertices, [&](int a) {
    thread_local std::vector<std::pair<int, int>> group;
    group.clear();
    for (int k = t.out_start[a]; k < t.out_start[a + 1]; ++k) group.emplace_back(t.to(t.out_he[k]), t.out_he[k]);
    std::sort(group.begin(), group.end());
    for (size_t i = 0; i < group.size(); ++i)
      std::tie(t.sorted_to[t.out_start[a] + i], t.by_target[t.out_start[a] + i]) = group[i];
  });
  // A twin exists only for a manifold, consistently oriented edge: one a->b and one b->a.
  // Each half-edge decides its own twin, so the vertices are independent. Within a's group the
  // half-edges to b are adjacent.
  t.twin.assign(nh, -1);
  tbb::parallel_for(0, num_vertices, [&](int a) {
    const int first = t.out_start[a], last = t.out_start[a + 1];
    for (int k = first; k < last; ++k) {
      const int b = t.sorted_to[k];
      if ((k > first && t.sorted_to[k - 1] == b) || (k + 1 < last && t.sorted_to[k + 1] == b)) continue;
      const auto [lo, hi] = targets(t, b, a);
      if (hi - lo == 1) t.twin[t.by_target[k]] = t.by_target[lo];
    }
  });
  return t;
}

}  // namespace polycube::detail
