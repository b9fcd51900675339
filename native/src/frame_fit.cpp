#include "frame_fit.h"

#include <Eigen/Eigenvalues>
#include <Eigen/SVD>

#include <algorithm>
#include <array>

namespace polycube::detail {

namespace {

Eigen::VectorXd patch_areas(const LayoutGraph& graph, const Eigen::VectorXd& triangle_area) {
  Eigen::VectorXd area = Eigen::VectorXd::Zero(graph.num_patches());
  for (int f = 0; f < int(triangle_area.size()); ++f) area[graph.face_patch[f]] += triangle_area[f];
  return area;
}

}  // namespace

MeshSummary summarize(const LayoutGraph& graph, const RowMatrixX3d& V, const RowMatrixX3i& F) {
  const RowMatrixX3d A = triangle_area_vectors(V, F);
  const Eigen::VectorXd area = 0.5 * A.rowwise().norm();
  MeshSummary m{patch_mean_normals(graph, A), patch_areas(graph, area), Eigen::Vector3d::Zero()};
  for (int f = 0; f < F.rows(); ++f)
    m.centroid += area[f] * (V.row(F(f, 0)) + V.row(F(f, 1)) + V.row(F(f, 2))).transpose() / 3.0;
  m.centroid /= area.sum();
  return m;
}

double frame_scale(const RowMatrixX3d& V, const std::vector<int>& loose, const Eigen::Vector3d& centroid,
                   const Eigen::Matrix3d& R) {
  const RowMatrixX3d rotated = (V.rowwise() - centroid.transpose()) * R;
  const auto [lo, hi] = surface_box(rotated, loose);
  return (hi - lo).norm();
}

// Signs s_p and Procrustes alternately maximise sum_p A_p s_p n_p . (R e_axis(p)).
Eigen::Matrix3d fit_rotation(const RowMatrixX3d& normals, const Eigen::VectorXd& area,
                             const std::vector<int>& patch_axis) {
  const int P = int(patch_axis.size());
  Eigen::Matrix3d D;  // columns: initial axis directions
  for (int a = 0; a < 3; ++a) {
    Eigen::Matrix3d S = Eigen::Matrix3d::Zero();
    for (int p = 0; p < P; ++p)
      if (patch_axis[p] == a) S += area[p] * normals.row(p).transpose() * normals.row(p);
    D.col(a) = Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(S).eigenvectors().col(2);
  }
  // Eigenvector signs are arbitrary; a right-handed start makes every start converge to the
  // same R up to a half turn about an axis, which the canonical signs below remove.
  if (D.determinant() < 0) D.col(2) = -D.col(2);
  std::vector<int> sign(P, 0);
  Eigen::Matrix3d R = D;
  for (int iteration = 0; iteration < 100; ++iteration) {
    bool changed = false;
    for (int p = 0; p < P; ++p) {
      const int s = normals.row(p).dot(R.col(patch_axis[p])) < 0 ? -1 : 1;
      changed |= s != sign[p];
      sign[p] = s;
    }
    if (!changed) break;
    Eigen::Matrix3d M = Eigen::Matrix3d::Zero();
    for (int p = 0; p < P; ++p)
      M.col(patch_axis[p]) += area[p] * sign[p] * normals.row(p).transpose();
    Eigen::JacobiSVD<Eigen::Matrix3d> svd(M, Eigen::ComputeFullU | Eigen::ComputeFullV);
    Eigen::Matrix3d fix = Eigen::Matrix3d::Identity();
    fix(2, 2) = (svd.matrixU() * svd.matrixV().transpose()).determinant() < 0 ? -1 : 1;
    R = svd.matrixU() * fix * svd.matrixV().transpose();
  }
  // Canonical signs from the graph, not the pose: the first patch of axes 0 and 1 faces +e_a
  // (a half turn about the remaining axis keeps det = +1).
  for (int a = 0; a < 2; ++a) {
    const auto first = std::find(patch_axis.begin(), patch_axis.end(), a);
    if (first == patch_axis.end()) continue;
    if (normals.row(first - patch_axis.begin()).dot(R.col(a)) < 0) {
      R.col(a) = -R.col(a);
      R.col(2) = -R.col(2);
    }
  }
  return R;
}

std::pair<size_t, Eigen::Matrix3d> closest_to_identity(const std::vector<Eigen::Matrix3d>& rotations) {
  static const std::array<Eigen::Vector3d, 4> flips = {
      Eigen::Vector3d(1, 1, 1), Eigen::Vector3d(1, -1, -1), Eigen::Vector3d(-1, 1, -1),
      Eigen::Vector3d(-1, -1, 1)};
  double best = -1e300;
  std::pair<size_t, Eigen::Matrix3d> chosen{0, Eigen::Matrix3d::Identity()};
  for (size_t k = 0; k < rotations.size(); ++k)
    for (const Eigen::Vector3d& f : flips) {
      const Eigen::Matrix3d R = rotations[k] * f.asDiagonal();
      if (R.trace() > best + 1e-12) {
        best = R.trace();
        chosen = {k, R};
      }
    }
  return chosen;
}

}  // namespace polycube::detail
