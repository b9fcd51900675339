// A quad's corner measures, shared by the quad mesh and the hex mesh's boundary: Verdict's
// centre normal, the scaled Jacobian of one corner against a unit normal, and a corner judged
// both ways: against the quad's centre normal (Verdict's; negative where the quad is not
// convex) and against the input's normal under the corner (negative where the quad folds over
// a sharp edge of the input, or is turned over, which Verdict's measure, seeing the quad alone,
// misses).
#pragma once

#include <Eigen/Core>

#include <algorithm>
#include <limits>

namespace polycube::detail {

// The unit normal of a quad through its diagonals; zero when they are parallel.
inline Eigen::Vector3d centre_normal(const Eigen::Vector3d x[4]) {
  return ((x[1] - x[0]) - (x[3] - x[2])).cross((x[2] - x[1]) - (x[0] - x[3])).normalized();
}

// The cross product of the edges into and out of corner k over their lengths, dotted with the
// unit normal n; -1 for a zero-length edge.
inline double corner_jacobian(const Eigen::Vector3d x[4], int k, const Eigen::Vector3d& n) {
  const Eigen::Vector3d in = x[k] - x[(k + 3) % 4], out = x[(k + 1) % 4] - x[k];
  const double length = in.norm() * out.norm();
  return length > std::numeric_limits<double>::min() ? n.dot(in.cross(out)) / length : -1;
}

// Corner k of x against both the centre normal c and n (the input's normal under it).
inline double surface_corner(const Eigen::Vector3d x[4], int k, const Eigen::Vector3d& c, const Eigen::Vector3d& n) {
  return std::min(corner_jacobian(x, k, c), corner_jacobian(x, k, n));
}

// The least surface_corner of x, corner k against n[k].
inline double surface_jacobian(const Eigen::Vector3d x[4], const Eigen::Vector3d n[4]) {
  const Eigen::Vector3d c = centre_normal(x);
  double worst = 1;
  for (int k = 0; k < 4; ++k) worst = std::min(worst, surface_corner(x, k, c, n[k]));
  return std::max(-1.0, worst);
}

}  // namespace polycube::detail
