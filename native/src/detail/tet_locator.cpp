#include "detail/tet_locator.h"

#include "detail/require.h"

#include <Eigen/Dense>

#include <algorithm>
#include <cmath>

namespace polycube::detail {

TetLocator::TetLocator(const RowMatrixX3d& X, const Simplices<3>& T) : X_(&X), T_(&T) {
  POLYCUBE_REQUIRE(T.rows() > 0, "point location in an empty tet mesh");
  origin_ = X.colwise().minCoeff().transpose();
  const Eigen::Vector3d extent = X.colwise().maxCoeff().transpose() - origin_;
  cell_ = std::max(std::cbrt(extent.prod() / double(T.rows())), 1e-12 * extent.maxCoeff());
  dims_ = (extent / cell_).array().floor().cast<int>().max(0) + 1;
  inverse_.resize(T.rows());
  std::vector<std::pair<Eigen::Vector3i, Eigen::Vector3i>> range(T.rows());
  std::vector<int> count(dims_.prod() + 1, 0);
  for (int t = 0; t < T.rows(); ++t) {
    Eigen::Matrix3d M;
    Eigen::Vector3d lo = X.row(T(t, 0)).transpose(), hi = lo;
    for (int i = 1; i < 4; ++i) {
      const Eigen::Vector3d p = X.row(T(t, i)).transpose();
      M.col(i - 1) = p - X.row(T(t, 0)).transpose();
      lo = lo.cwiseMin(p), hi = hi.cwiseMax(p);
    }
    inverse_[t] = M.inverse();
    range[t] = {bucket(lo), bucket(hi)};
    for (int z = range[t].first.z(); z <= range[t].second.z(); ++z)
      for (int y = range[t].first.y(); y <= range[t].second.y(); ++y)
        for (int x = range[t].first.x(); x <= range[t].second.x(); ++x) ++count[index({x, y, z}) + 1];
  }
  for (size_t b = 1; b < count.size(); ++b) count[b] += count[b - 1];
  start_ = count;
  tets_.resize(count.back());
  for (int t = 0; t < T.rows(); ++t)
    for (int z = range[t].first.z(); z <= range[t].second.z(); ++z)
      for (int y = range[t].first.y(); y <= range[t].second.y(); ++y)
        for (int x = range[t].first.x(); x <= range[t].second.x(); ++x) tets_[count[index({x, y, z})]++] = t;
}

Eigen::Vector3i TetLocator::bucket(const Eigen::Vector3d& p) const {
  const Eigen::Vector3i b = ((p - origin_) / cell_).array().floor().cast<int>();
  return b.cwiseMax(0).cwiseMin(dims_ - Eigen::Vector3i::Ones());
}

TetLocation TetLocator::locate(const Eigen::Vector3d& p) const {
  const int b = index(bucket(p));
  TetLocation best;
  double best_min = -std::numeric_limits<double>::infinity();
  for (int k = start_[b]; k < start_[b + 1]; ++k) {
    const int t = tets_[k];
    const Eigen::Vector3d w = inverse_[t] * (p - X_->row((*T_)(t, 0)).transpose());
    const Eigen::Vector4d bary(1 - w.sum(), w.x(), w.y(), w.z());
    const double m = bary.minCoeff();
    if (m > best_min) best_min = m, best.tet = t, best.barycentric = bary;
    if (m >= 0) break;
  }
  POLYCUBE_REQUIRE(best.tet >= 0, "a point outside the tet mesh's buckets");
  if (best_min < 0) {
    best.outside = -best_min;
    best.barycentric = best.barycentric.cwiseMax(0);
    best.barycentric /= best.barycentric.sum();
  }
  return best;
}

}  // namespace polycube::detail
