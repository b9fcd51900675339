#include "detail/triangle_bvh.h"

#include <algorithm>
#include <limits>
#include <numeric>

namespace polycube::detail {

Eigen::Vector3d closest_barycentric(const Eigen::Vector3d& p, const Eigen::Vector3d& a,
                                    const Eigen::Vector3d& b, const Eigen::Vector3d& c) {
  const Eigen::Vector3d ab = b - a, ac = c - a, ap = p - a;
  const double d1 = ab.dot(ap), d2 = ac.dot(ap);
  if (d1 <= 0 && d2 <= 0) return {1, 0, 0};
  const Eigen::Vector3d bp = p - b;
  const double d3 = ab.dot(bp), d4 = ac.dot(bp);
  if (d3 >= 0 && d4 <= d3) return {0, 1, 0};
  const double vc = d1 * d4 - d3 * d2;
  if (vc <= 0 && d1 >= 0 && d3 <= 0) {
    const double v = d1 / (d1 - d3);
    return {1 - v, v, 0};
  }
  const Eigen::Vector3d cp = p - c;
  const double d5 = ab.dot(cp), d6 = ac.dot(cp);
  if (d6 >= 0 && d5 <= d6) return {0, 0, 1};
  const double vb = d5 * d2 - d1 * d6;
  if (vb <= 0 && d2 >= 0 && d6 <= 0) {
    const double w = d2 / (d2 - d6);
    return {1 - w, 0, w};
  }
  const double va = d3 * d6 - d5 * d4;
  if (va <= 0 && d4 - d3 >= 0 && d5 - d6 >= 0) {
    const double w = (d4 - d3) / ((d4 - d3) + (d5 - d6));
    return {0, 1 - w, w};
  }
  const double denom = 1 / (va + vb + vc);
  const double v = vb * denom, w = vc * denom;
  return {1 - v - w, v, w};
}

TriangleBvh::TriangleBvh(const RowMatrixX3d& V, const RowMatrixX3i& F, std::vector<int> triangles)
    : V_(&V), F_(&F), triangles_(std::move(triangles)) {
  if (triangles_.empty()) {
    triangles_.resize(F.rows());
    std::iota(triangles_.begin(), triangles_.end(), 0);
  }
  if (triangles_.empty()) return;
  std::vector<Eigen::Vector3d> centroid(F.rows());
  for (int t : triangles_)
    centroid[t] = (V.row(F(t, 0)) + V.row(F(t, 1)) + V.row(F(t, 2))).transpose() / 3;
  nodes_.reserve(2 * triangles_.size() / 4 + 1);
  build(0, int(triangles_.size()), centroid);
}

int TriangleBvh::build(int begin, int end, const std::vector<Eigen::Vector3d>& centroid) {
  const int id = int(nodes_.size());
  nodes_.emplace_back();
  Eigen::AlignedBox3d box, centres;
  for (int k = begin; k < end; ++k) {
    const int t = triangles_[k];
    for (int i = 0; i < 3; ++i) box.extend(V_->row((*F_)(t, i)).transpose());
    centres.extend(centroid[t]);
  }
  nodes_[id].box = box;
  nodes_[id].begin = begin, nodes_[id].end = end;
  constexpr int kLeaf = 4;
  if (end - begin <= kLeaf) return id;
  int axis;
  centres.sizes().maxCoeff(&axis);
  const int mid = (begin + end) / 2;
  std::nth_element(triangles_.begin() + begin, triangles_.begin() + mid, triangles_.begin() + end,
                   [&](int a, int b) { return centroid[a][axis] < centroid[b][axis]; });
  const int left = build(begin, mid, centroid);
  const int right = build(mid, end, centroid);
  nodes_[id].left = left, nodes_[id].right = right;
  return id;
}

ClosestPoint TriangleBvh::closest(const Eigen::Vector3d& p) const {
  ClosestPoint best;
  best.squared_distance = std::numeric_limits<double>::infinity();
  if (nodes_.empty()) return best;
  int stack[128];
  int top = 0;
  stack[top++] = 0;
  while (top > 0) {
    const Node& node = nodes_[stack[--top]];
    if (node.box.squaredExteriorDistance(p) >= best.squared_distance) continue;
    if (node.left < 0) {
      for (int k = node.begin; k < node.end; ++k) {
        const int t = triangles_[k];
        const Eigen::Vector3d a = V_->row((*F_)(t, 0)), b = V_->row((*F_)(t, 1)), c = V_->row((*F_)(t, 2));
        const Eigen::Vector3d w = closest_barycentric(p, a, b, c);
        const double d = (w[0] * a + w[1] * b + w[2] * c - p).squaredNorm();
        if (d < best.squared_distance) best = {t, w, d};
      }
      continue;
    }
    // Nearer child last, so it is searched first and prunes the other.
    const double dl = nodes_[node.left].box.squaredExteriorDistance(p);
    const double dr = nodes_[node.right].box.squaredExteriorDistance(p);
    if (dl < dr) stack[top++] = node.right, stack[top++] = node.left;
    else stack[top++] = node.left, stack[top++] = node.right;
  }
  return best;
}

}  // namespace polycube::detail
