// Closest points on a set of triangles: a bounding-volume hierarchy of axis-aligned boxes
// (median splits on the longest axis). Serves the quad pull-back (point location on a planar
// face: the closest triangle contains the point) and the Hausdorff distance.
#pragma once

#include "polycube/types.h"

#include <Eigen/Geometry>

#include <vector>

namespace polycube::detail {

struct ClosestPoint {
  int triangle = -1;               // row of F
  Eigen::Vector3d barycentric{1, 0, 0};  // weights of F(triangle, 0..2)
  double squared_distance = 0;
};

// The closest point of triangle (a, b, c) to p (Ericson, Real-Time Collision Detection 5.1.5).
Eigen::Vector3d closest_barycentric(const Eigen::Vector3d& p, const Eigen::Vector3d& a,
                                    const Eigen::Vector3d& b, const Eigen::Vector3d& c);

class TriangleBvh {
 public:
  // V #V by 3, F #F by 3; `triangles` the rows of F to index (all of them when empty). V and F
  // are referenced, not copied: they must outlive the tree.
  TriangleBvh(const RowMatrixX3d& V, const RowMatrixX3i& F, std::vector<int> triangles = {});

  ClosestPoint closest(const Eigen::Vector3d& p) const;  // triangle -1 when the set is empty

 private:
  struct Node {
    Eigen::AlignedBox3d box;
    int left = -1, right = -1;  // children; leaves have -1 and own triangles_[begin, end)
    int begin = 0, end = 0;
  };
  int build(int begin, int end, const std::vector<Eigen::Vector3d>& centroid);

  const RowMatrixX3d* V_;
  const RowMatrixX3i* F_;
  std::vector<int> triangles_;
  std::vector<Node> nodes_;
};

}  // namespace polycube::detail
