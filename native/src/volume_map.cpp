#include "polycube/volume_map.h"

#include "detail/require.h"
#include "detail/stage_timer.h"
#include "detail/untangle.h"

#include <Eigen/CholmodSupport>
#include <Eigen/SparseCore>


namespace polycube {

namespace {

// ============================================================================================
// Harmonic map
// ============================================================================================

// The Laplacian as a symmetric matrix L (x^T L x the Dirichlet energy): for Cotangent the
// stiffness matrix sum_t vol_t grad phi_i . grad phi_j of linear elements on the input.
Eigen::SparseMatrix<double> laplacian(const TetMesh& tets, VolumeMapOptions::Weights weights) {
  std::vector<Eigen::Triplet<double>> entries;
  entries.reserve(16 * tets.T.rows());
  for (int t = 0; t < tets.T.rows(); ++t) {
    Eigen::Matrix<double, 4, 4> K;
    if (weights == VolumeMapOptions::Weights::Uniform) {
      K.setConstant(-1.0 / 2);  // every edge is in several tetrahedra; the sum is what counts
      K.diagonal().setConstant(3.0 / 2);
    } else {
      Eigen::Matrix3d M;
      for (int i = 0; i < 3; ++i) M.col(i) = (tets.V.row(tets.T(t, i + 1)) - tets.V.row(tets.T(t, 0))).transpose();
      const Eigen::Matrix3d Mi = M.inverse();  // rows: gradients of phi_1..phi_3
      Eigen::Matrix<double, 4, 3> G;
      G.row(0) = -Mi.colwise().sum();
      G.bottomRows<3>() = Mi;
      K = (M.determinant() / 6) * G * G.transpose();
    }
    for (int i = 0; i < 4; ++i)
      for (int j = 0; j < 4; ++j) entries.emplace_back(tets.T(t, i), tets.T(t, j), K(i, j));
  }
  Eigen::SparseMatrix<double> L(tets.V.rows(), tets.V.rows());
  L.setFromTriplets(entries.begin(), entries.end());
  return L;
}

// Interior rows of X minimize the Dirichlet energy with the boundary rows held: L_II X_I = -L_IB X_B.
void harmonic(const TetMesh& tets, VolumeMapOptions::Weights weights, RowMatrixX3d& X) {
  const int n = int(tets.V.rows()), nb = tets.boundary, ni = n - nb;
  if (ni == 0) return;
  const Eigen::SparseMatrix<double> L = laplacian(tets, weights);
  const Eigen::SparseMatrix<double> L_II = L.bottomRightCorner(ni, ni);
  const Eigen::SparseMatrix<double> L_IB = L.bottomLeftCorner(ni, nb);
  Eigen::CholmodDecomposition<Eigen::SparseMatrix<double>> solver;
  solver.compute(L_II);
  POLYCUBE_REQUIRE(solver.info() == Eigen::Success, "harmonic volume map: Laplacian not positive definite");
  const Eigen::MatrixXd rhs = -(L_IB * X.topRows(nb));
  const Eigen::MatrixXd x = solver.solve(rhs);
  X.bottomRows(ni) = x;
}

double signed_volume(const RowMatrixX3d& X, const Eigen::RowVector4i& t) {
  return detail::tet_volume(X.row(t[0]), X.row(t[1]), X.row(t[2]), X.row(t[3]));
}

}  // namespace

VolumeMapResult map_volume(const TetMesh& tets, const RowMatrixX3d& boundary, const VolumeMapOptions& options) {
  VolumeMapResult result;
  if (boundary.rows() != tets.boundary || tets.boundary > tets.V.rows() || !(options.degenerate_volume >= 0)) {
    result.report.add({ErrorCode::InvalidArgument, "boundary must have one row per surface vertex of the tet mesh",
                       {}, {}, {}, {}, {}});
    return result;
  }
  detail::StageTimer timer(result.time_ms);
  VolumeMap& map = result.map;
  map.X = RowMatrixX3d::Zero(tets.V.rows(), 3);
  map.X.topRows(tets.boundary) = boundary;
  harmonic(tets, options.weights, map.X);
  timer.lap("harmonic");

  // The boundary alone fixes the enclosed volume (divergence theorem), whatever the interior.
  double volume = 0;
  for (int t = 0; t < tets.T.rows(); ++t) volume += signed_volume(map.X, tets.T.row(t));
  POLYCUBE_REQUIRE(volume > 0, "the target surface is oriented against the tet mesh");
  const double mean = volume / double(tets.T.rows());
  const double min_volume = options.degenerate_volume * mean;
  map.initial_inverted = int(detail::folded_tets(tets.T, map.X, min_volume).size());
  map.inverted = map.initial_inverted;
  double input_volume = 0;
  for (int t = 0; t < tets.T.rows(); ++t) input_volume += signed_volume(tets.V, tets.T.row(t));
  const detail::ReferenceTets ref = detail::reference_tets(tets.T, tets.V, volume / input_volume);
  std::vector<char> fixed(tets.V.rows(), 0);
  std::fill(fixed.begin(), fixed.begin() + tets.boundary, 1);
  if (map.inverted > 0) map.inverted = detail::untangle(tets.T, ref, fixed, min_volume, options.untangle, map.X);
  timer.lap("untangle");
  if (options.relax && map.inverted == 0) {
    // The barrier keeps it foldover-free; keep the untangled map should it end folded anyway.
    RowMatrixX3d relaxed = map.X;
    if (detail::relax(tets.T, ref, fixed, min_volume, options.untangle, relaxed) == 0) map.X = std::move(relaxed);
  }
  timer.lap("relax");

  map.volume = 0;
  map.min_volume = std::numeric_limits<double>::infinity();
  for (int t = 0; t < tets.T.rows(); ++t) {
    const double v = signed_volume(map.X, tets.T.row(t));
    map.volume += v;
    map.min_volume = std::min(map.min_volume, v / mean);
  }
  if (map.inverted > 0)
    result.report.add({ErrorCode::SelfIntersection,
                       std::to_string(map.inverted) + " tetrahedra stay inverted in the volume map", {}, {}, {}, {}, {}});
  return result;
}

}  // namespace polycube
