// Point location in a tetrahedral mesh: a uniform grid of buckets over the tetrahedra's
// bounding boxes (about one bucket per tetrahedron). Serves the hex pull-back, whose points
// all lie in the mesh. Internal to HexMesh.
#pragma once

#include "detail/untangle.h"

#include <vector>

namespace polycube::detail {

struct TetLocation {
  int tet = -1;                                // row of T
  Eigen::Vector4d barycentric{1, 0, 0, 0};     // weights of T(tet, 0..3), >= 0, sum 1
  double outside = 0;                          // how far the weights were clamped (0 inside)
};

class TetLocator {
 public:
  // X #V by 3, T #T by 4 positive tetrahedra; referenced, not copied: they must outlive this.
  TetLocator(const RowMatrixX3d& X, const Simplices<3>& T);

  // The tetrahedron holding p; for a point just outside (rounding on the boundary) the bucket's
  // least violated one, its weights clamped.
  TetLocation locate(const Eigen::Vector3d& p) const;

 private:
  Eigen::Vector3i bucket(const Eigen::Vector3d& p) const;
  int index(const Eigen::Vector3i& b) const { return (b.z() * dims_.y() + b.y()) * dims_.x() + b.x(); }

  const RowMatrixX3d* X_;
  const Simplices<3>* T_;
  std::vector<Eigen::Matrix3d> inverse_;  // per tet: maps p - X(T(t, 0)) to weights 1..3
  Eigen::Vector3d origin_;
  double cell_ = 1;
  Eigen::Vector3i dims_;
  std::vector<int> start_, tets_;  // bucket b holds tets_[start_[b], start_[b + 1])
};

}  // namespace polycube::detail
