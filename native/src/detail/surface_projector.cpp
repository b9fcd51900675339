#include "detail/surface_projector.h"

#include "detail/require.h"

#include <tbb/parallel_for.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>

namespace polycube::detail {

std::vector<std::vector<int>> vertex_patches(int vertices, const RowMatrixX4i& Q, const Eigen::VectorXi& face_patch,
                                             const Eigen::VectorXi& node_vertex) {
  std::vector<std::vector<int>> patches(vertices);
  for (int q = 0; q < Q.rows(); ++q)
    for (int k = 0; k < 4; ++k) patches[Q(q, k)].push_back(face_patch[q]);
  for (auto& p : patches) {
    std::sort(p.begin(), p.end());
    p.erase(std::unique(p.begin(), p.end()), p.end());
  }
  for (int n = 0; n < node_vertex.size(); ++n)
    if (node_vertex[n] >= 0) patches[node_vertex[n]].assign(3, -1);
  return patches;
}

std::vector<char> arc_vertices_next_to(const RowMatrixX4i& Q, const std::vector<std::vector<int>>& on,
                                       const std::vector<char>& corner) {
  std::vector<char> out(on.size(), 0);
  for (int q = 0; q < Q.rows(); ++q)
    for (int k = 0; k < 4; ++k) {
      const int a = Q(q, k), b = Q(q, (k + 1) % 4);
      if (corner[a] && on[b].size() == 2) out[b] = 1;
      if (corner[b] && on[a].size() == 2) out[a] = 1;
    }
  return out;
}

SurfaceProjector::SurfaceProjector(const RowMatrixX3d& V, const RowMatrixX3i& F, const Eigen::VectorXi& face_patch,
                                   std::vector<std::vector<int>> patches, const std::vector<int>& only,
                                   std::vector<char> across)
    : V_(V), F_(F), patches_(std::move(patches)), across_(std::move(across)) {
  across_.resize(patches_.size(), 0);
  POLYCUBE_REQUIRE(face_patch.size() == F.rows(), "one patch per surface triangle");
  const int np = face_patch.size() ? face_patch.maxCoeff() + 1 : 0;
  std::vector<char> indexed(np, only.empty());
  for (int p : only)
    if (p >= 0 && p < np) indexed[p] = 1;
  std::vector<std::vector<int>> triangles(np);
  for (int t = 0; t < F.rows(); ++t)
    if (indexed[face_patch[t]]) triangles[face_patch[t]].push_back(t);
  bvh_.resize(np);
  tbb::parallel_for(0, np, [&](int p) {
    if (!triangles[p].empty()) bvh_[p] = std::make_unique<TriangleBvh>(V, F, std::move(triangles[p]));
  });
  // An arc is the mesh edges whose two triangles lie on different patches: sorted by their
  // vertex pair, an edge's two sides are neighbours. Only edges between two vertices on two
  // patches can be such.
  std::vector<int> seen(V.rows(), -1);  // a patch of the vertex's triangles; -2: two of them
  for (int t = 0; t < F.rows(); ++t)
    if (indexed[face_patch[t]])
      for (int k = 0; k < 3; ++k) {
        int& p = seen[F(t, k)];
        p = p == -1 || p == face_patch[t] ? face_patch[t] : -2;
      }
  std::vector<std::array<int, 3>> sides;  // min vertex, max vertex, patch
  for (int t = 0; t < F.rows(); ++t)
    if (indexed[face_patch[t]])
      for (int k = 0; k < 3; ++k) {
        const auto [a, b] = std::minmax(F(t, k), F(t, (k + 1) % 3));
        if (seen[a] == -2 && seen[b] == -2) sides.push_back({a, b, face_patch[t]});
      }
  std::sort(sides.begin(), sides.end());
  for (size_t i = 0; i + 1 < sides.size(); ++i) {
    const auto &s = sides[i], &twin = sides[i + 1];
    if (s[0] == twin[0] && s[1] == twin[1] && s[2] != twin[2])
      arcs_[{std::min(s[2], twin[2]), std::max(s[2], twin[2])}].emplace_back(s[0], s[1]);
  }
}

bool SurfaceProjector::movable(int v) const {
  const std::vector<int>& p = patches_[v];
  const auto indexed = [&](int patch) { return patch >= 0 && patch < int(bvh_.size()) && bvh_[patch]; };
  if (p.size() == 1) return indexed(p[0]);
  if (p.size() == 2 && across_[v]) return indexed(p[0]) && indexed(p[1]);
  return p.size() == 2 && arcs_.count({std::min(p[0], p[1]), std::max(p[0], p[1])});
}

Eigen::RowVector3d SurfaceProjector::project(int v, const Eigen::RowVector3d& x) const {
  const std::vector<int>& p = patches_[v];
  if (p.size() == 1 || across_[v]) {
    ClosestPoint c = bvh_[p[0]]->closest(x.transpose());
    if (p.size() == 2) {
      const ClosestPoint other = bvh_[p[1]]->closest(x.transpose());
      if (other.squared_distance < c.squared_distance) c = other;
    }
    Eigen::RowVector3d out = Eigen::RowVector3d::Zero();
    for (int i = 0; i < 3; ++i) out += c.barycentric[i] * V_.row(F_(c.triangle, i));
    return out;
  }
  Eigen::RowVector3d best = x;
  double best_d = std::numeric_limits<double>::infinity();
  for (const auto& [i, j] : arcs_.at({std::min(p[0], p[1]), std::max(p[0], p[1])})) {
    const Eigen::RowVector3d a = V_.row(i), d = V_.row(j) - a;
    const double t = std::clamp((x - a).dot(d) / std::max(d.squaredNorm(), 1e-300), 0.0, 1.0);
    const Eigen::RowVector3d c = a + t * d;
    const double dist = (c - x).squaredNorm();
    if (dist < best_d) best_d = dist, best = c;
  }
  return best;
}

Eigen::Vector3d SurfaceProjector::normal(int patch, const Eigen::Vector3d& x) const {
  const int t = bvh_[patch]->closest(x).triangle;
  const Eigen::Vector3d a = V_.row(F_(t, 0)), b = V_.row(F_(t, 1)), c = V_.row(F_(t, 2));
  return (b - a).cross(c - a).normalized();
}

double SurfaceProjector::distance(int patch, const Eigen::Vector3d& x) const {
  return std::sqrt(bvh_[patch]->closest(x).squared_distance);
}

Eigen::Vector3d SurfaceProjector::normal_under(int v, int patch, const Eigen::Vector3d& probe) const {
  const std::vector<int>& p = patches_[v];
  if (p.size() == 2) {
    const int other = p[0] == patch ? p[1] : p[0];
    if (other != patch && other >= 0 && other < int(bvh_.size()) && bvh_[other] &&
        distance(other, probe) < distance(patch, probe))
      return normal(other, probe);
  }
  return normal(patch, probe);
}

}  // namespace polycube::detail
