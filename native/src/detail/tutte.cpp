#include "detail/tutte.h"

#include "detail/require.h"

#include <Eigen/CholmodSupport>
#include <Eigen/Geometry>
#include <Eigen/SparseCore>

#include <algorithm>
#include <stdexcept>

namespace polycube::detail {

namespace {

// Half the cotangent at corner i: triangle t's share of the weight of the edge opposite i.
Eigen::Vector3d half_cotangents(const RowMatrixX3d& P, const Eigen::Vector3i& t) {
  Eigen::Vector3d w;
  for (int i = 0; i < 3; ++i) {
    const Eigen::Vector3d a = P.row(t[(i + 1) % 3]) - P.row(t[i]);
    const Eigen::Vector3d b = P.row(t[(i + 2) % 3]) - P.row(t[i]);
    w[i] = 0.5 * a.dot(b) / a.cross(b).norm();
  }
  return w;
}

}  // namespace

void tutte_map(const RowMatrixX3i& F, const RowMatrixX3d& P, const std::vector<char>& fixed,
               const TutteOptions& options, RowMatrixX2d& X) {
  const int n = int(fixed.size());
  std::vector<int> var(n, -1);
  int nfree = 0;
  for (int i = 0; i < n; ++i)
    if (!fixed[i]) var[i] = nfree++;
  if (nfree == 0) return;

  // Edge weights summed over both triangles first, then clamped: a clamped sum stays positive.
  // Every edge at a free vertex has two triangles, so uniform weights are all 2.
  const bool cotangent = options.cotangent;
  std::vector<Eigen::Triplet<double>> edges;
  edges.reserve(3 * F.rows());
  for (int f = 0; f < F.rows(); ++f) {
    const Eigen::Vector3i t = F.row(f);
    const Eigen::Vector3d w = cotangent ? half_cotangents(P, t) : Eigen::Vector3d::Ones();
    for (int i = 0; i < 3; ++i) {
      const int a = t[(i + 1) % 3], b = t[(i + 2) % 3];
      edges.emplace_back(std::min(a, b), std::max(a, b), w[i]);
    }
  }
  Eigen::SparseMatrix<double> W(n, n);
  W.setFromTriplets(edges.begin(), edges.end());

  std::vector<Eigen::Triplet<double>> L;
  Eigen::Matrix<double, Eigen::Dynamic, 2> rhs = Eigen::Matrix<double, Eigen::Dynamic, 2>::Zero(nfree, 2);
  auto add = [&](int i, int j, double w) {  // row of free vertex i, neighbour j
    L.emplace_back(var[i], var[i], w);
    if (var[j] >= 0) L.emplace_back(var[i], var[j], -w);
    else rhs.row(var[i]) += w * X.row(j);
  };
  for (int k = 0; k < W.outerSize(); ++k)
    for (Eigen::SparseMatrix<double>::InnerIterator it(W, k); it; ++it) {
      const double w = cotangent ? std::max(it.value(), options.cotangent_floor) : it.value();
      const int i = int(it.row()), j = int(it.col());
      if (var[i] >= 0) add(i, j, w);
      if (var[j] >= 0) add(j, i, w);
    }
  Eigen::SparseMatrix<double> A(nfree, nfree);
  A.setFromTriplets(L.begin(), L.end());

  Eigen::CholmodDecomposition<Eigen::SparseMatrix<double>> solver;
  solver.compute(A);
  POLYCUBE_REQUIRE(solver.info() == Eigen::Success, "Tutte system is not positive definite");
  const Eigen::Matrix<double, Eigen::Dynamic, 2> x = solver.solve(rhs);
  for (int i = 0; i < n; ++i)
    if (var[i] >= 0) X.row(i) = x.row(var[i]);
}

}  // namespace polycube::detail
