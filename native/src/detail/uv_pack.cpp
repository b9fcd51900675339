#include "detail/uv_pack.h"

#include <algorithm>
#include <numeric>

namespace polycube::detail {

namespace {

// Left to right on shelves of decreasing height; false when the shelves overflow the square.
bool place(const std::vector<Eigen::Vector2d>& flat, const std::vector<int>& order, double s,
           double margin, std::vector<Eigen::Vector2d>& origin) {
  double x = 0, y = 0, shelf = 0;
  for (int i : order) {
    const double w = flat[i].x() * s + margin, h = flat[i].y() * s + margin;
    if (w > 1) return false;
    if (x + w > 1) y += shelf, x = 0, shelf = 0;
    if (shelf == 0) shelf = h;  // the first box of a shelf is its tallest
    origin[i] = Eigen::Vector2d(x + 0.5 * margin, y + 0.5 * margin);
    x += w;
  }
  return y + shelf <= 1;
}

}  // namespace

Packing pack_rectangles(const std::vector<Eigen::Vector2d>& sizes, double margin) {
  const int n = int(sizes.size());
  Packing p;
  p.turned.resize(n);
  p.origin.resize(n);
  // Lying flat (height <= width) keeps shelves low.
  std::vector<Eigen::Vector2d> flat(n);
  double longest = 0;
  for (int i = 0; i < n; ++i) {
    p.turned[i] = sizes[i].y() > sizes[i].x();
    flat[i] = p.turned[i] ? Eigen::Vector2d(sizes[i].y(), sizes[i].x()) : sizes[i];
    longest = std::max(longest, flat[i].x());
  }
  std::vector<int> order(n);
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(), [&](int a, int b) { return flat[a].y() > flat[b].y(); });
  double lo = 0, hi = (1 - margin) / longest;
  std::vector<Eigen::Vector2d> trial(n);
  for (int it = 0; it < 60; ++it) {
    const double mid = 0.5 * (lo + hi);
    (place(flat, order, mid, margin, trial) ? lo : hi) = mid;
  }
  p.scale = lo;
  place(flat, order, lo, margin, p.origin);
  return p;
}

}  // namespace polycube::detail
