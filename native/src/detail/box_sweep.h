// Broad phase: pairs of overlapping closed axis-aligned boxes by sort-and-sweep.
#pragma once

#include <Eigen/Geometry>

#include <algorithm>
#include <numeric>
#include <utility>
#include <vector>

namespace polycube::detail {

// Pairs (i < j) whose closed boxes intersect (touching counts). Sweeps along the axis where
// the box centres spread most; O(n log n + candidate pairs along that axis).
template <int D>
std::vector<std::pair<int, int>> overlapping_pairs(
    const std::vector<Eigen::AlignedBox<double, D>>& boxes) {
  std::vector<std::pair<int, int>> pairs;
  if (boxes.empty()) return pairs;
  Eigen::Matrix<double, D, 1> lo = boxes[0].center(), hi = lo;
  for (const auto& b : boxes) {
    lo = lo.cwiseMin(b.center());
    hi = hi.cwiseMax(b.center());
  }
  int axis = 0;
  (hi - lo).maxCoeff(&axis);
  std::vector<int> order(boxes.size());
  std::iota(order.begin(), order.end(), 0);
  std::sort(order.begin(), order.end(), [&](int a, int b) {
    return boxes[a].min()[axis] < boxes[b].min()[axis];
  });
  std::vector<int> active;
  for (int k : order) {
    const double start = boxes[k].min()[axis];
    active.erase(std::remove_if(active.begin(), active.end(),
                                [&](int a) { return boxes[a].max()[axis] < start; }),
                 active.end());
    for (int a : active)
      if (boxes[a].intersects(boxes[k])) pairs.emplace_back(std::min(a, k), std::max(a, k));
    active.push_back(k);
  }
  return pairs;
}

}  // namespace polycube::detail
