// A quad's corners and their measures, shared by the quad mesh and the hex mesh's boundary: the
// corners and triangles of a quad, Verdict's centre normal, the scaled Jacobian of one corner
// against a unit normal, the input's normals under a set of quads' corners, and a corner judged
// both ways: against the quad's centre normal (Verdict's; negative where the quad is not convex)
// and against the input's normal under the corner (negative where the quad folds over a sharp
// edge of the input, or is turned over, which Verdict's measure, seeing the quad alone, misses).
#pragma once

#include "detail/surface_projector.h"

#include <Eigen/Core>

#include <algorithm>
#include <limits>
#include <vector>

namespace polycube::detail {

// Corners x of quad q of Q (#Q by 4 rows of V).
inline void corners_of(const RowMatrixX3d& V, const RowMatrixX4i& Q, int q, Eigen::Vector3d x[4]) {
  for (int k = 0; k < 4; ++k) x[k] = V.row(Q(q, k)).transpose();
}

// The shortest edge of quad q of Q (#Q by 4 rows of V).
inline double shortest_edge(const RowMatrixX3d& V, const RowMatrixX4i& Q, int q) {
  double d = std::numeric_limits<double>::infinity();
  for (int k = 0; k < 4; ++k) d = std::min(d, (V.row(Q(q, (k + 1) % 4)) - V.row(Q(q, k))).norm());
  return d;
}

// Elements whose shortest edge (one per element in `shortest`) is under 1 % of the median
// element's: crushed flat or with an edge collapsed, which the scaled Jacobian, blind to
// lengths, scores as well as a cube.
inline int crushed(std::vector<double> shortest) {
  if (shortest.empty()) return 0;
  const auto median = shortest.begin() + shortest.size() / 2;
  std::nth_element(shortest.begin(), median, shortest.end());  // reorders; the count is the same
  const double bound = 0.01 * *median;
  return int(std::count_if(shortest.begin(), shortest.end(), [&](double d) { return d < bound; }));
}

// Each quad q of Q as the triangles 2q (corners 0 1 2) and 2q + 1 (0 2 3). #2Q by 3.
inline RowMatrixX3i quad_triangles(const RowMatrixX4i& Q) {
  RowMatrixX3i T(2 * Q.rows(), 3);
  for (int q = 0; q < Q.rows(); ++q) {
    T.row(2 * q) << Q(q, 0), Q(q, 1), Q(q, 2);
    T.row(2 * q + 1) << Q(q, 0), Q(q, 2), Q(q, 3);
  }
  return T;
}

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

// A point just inside quad x from corner k, a thousandth of the way to its centre: where the
// input under the corner is looked up, so that a corner on an arc (or near a sharp edge) is judged
// by the side of the input the quad lies over.
inline Eigen::Vector3d inside_corner(const Eigen::Vector3d x[4], int k) {
  return x[k] + 1e-3 * ((x[0] + x[1] + x[2] + x[3]) / 4 - x[k]);
}

// The least surface_corner of x, corner k against n[k].
inline double surface_jacobian(const Eigen::Vector3d x[4], const Eigen::Vector3d n[4]) {
  const Eigen::Vector3d c = centre_normal(x);
  double worst = 1;
  for (int k = 0; k < 4; ++k) worst = std::min(worst, surface_corner(x, k, c, n[k]));
  return std::max(-1.0, worst);
}

// The input's normal under each corner of quads Q (#B by 4 rows of V, the patch of each #B),
// for the smoothers of the quad mesh and of the hexes' boundary faces: looked up just inside each
// corner where the vertices stand and kept until a vertex of the quad moves (look_up); at a
// trial position looked up afresh, and the last answer kept for the element and its corners.
class QuadCornerNormals {
 public:
  QuadCornerNormals(const RowMatrixX3d& V, const RowMatrixX4i& Q, std::vector<int> patch,
                    const SurfaceProjector& surface)
      : V_(V), Q_(Q), patch_(std::move(patch)), surface_(surface), at_(4 * Q.rows()), normal_(4 * Q.rows()) {}

  // The corners of quad b where its vertices stand now.
  void look_up(int b) {
    Eigen::Vector3d x[4];
    corners_of(V_, Q_, b, x);
    for (int k = 0; k < 4; ++k) {
      at_[4 * b + k] = x[k];
      normal_[4 * b + k] = surface_.normal_under(Q_(b, k), patch_[b], inside_corner(x, k));
    }
  }
  // Quad b after its vertex v moved: all its corners again (their points inside it moved too).
  void moved(int b, int v) {
    for (int k = 0; k < 4; ++k)
      if (Q_(b, k) == v) return look_up(b);
  }
  const Eigen::Vector3d& at(int b, int k) const { return at_[4 * b + k]; }

  // Both measures of each corner of quad b as it stands in V: against its centre normal, then
  // against the input's normal under it.
  void corners(int b, std::vector<double>& out) const {
    Eigen::Vector3d x[4];
    corners_of(V_, Q_, b, x);
    const Eigen::Vector3d centre = centre_normal(x);
    for (int k = 0; k < 4; ++k) {
      out.push_back(corner_jacobian(x, k, centre));
      out.push_back(corner_jacobian(x, k, x[k] == at_[4 * b + k] ? normal_[4 * b + k] : trial_normal(b, k, x)));
    }
  }

 private:
  Eigen::Vector3d trial_normal(int b, int k, const Eigen::Vector3d x[4]) const {
    thread_local const QuadCornerNormals* owner = nullptr;
    thread_local int last_b = -1, last_k = -1;
    thread_local Eigen::Vector3d last_x, last_normal;
    if (owner != this || b != last_b || k != last_k || x[k] != last_x)
      owner = this, last_b = b, last_k = k, last_x = x[k],
      last_normal = surface_.normal_under(Q_(b, k), patch_[b], inside_corner(x, k));
    return last_normal;
  }

  const RowMatrixX3d& V_;
  const RowMatrixX4i& Q_;
  const std::vector<int> patch_;
  const SurfaceProjector& surface_;
  std::vector<Eigen::Vector3d> at_, normal_;  // per corner of each quad: where, and the normal there
};

}  // namespace polycube::detail
