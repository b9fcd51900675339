#include "detail/unit_scale.h"

#include <algorithm>
#include <cfloat>
#include <cmath>

namespace polycube::detail {

bool distinguishable(double extent, double reach) {
  return extent >= kMinRelativeExtent * std::max(reach, DBL_MIN);
}

double box_diagonal(const Eigen::RowVector3d& lo, const Eigen::RowVector3d& hi) {
  // Halves first: hi - lo of two finite numbers may overflow where their halves do not.
  const Eigen::RowVector3d half = hi / 2 - lo / 2;
  return 2 * half.stableNorm();
}

int unit_exponent(const RowMatrixX3d& V, const RowMatrixX3i& F) {
  if (V.rows() == 0 || F.rows() == 0 || !V.allFinite()) return 0;
  if (F.minCoeff() < 0 || F.maxCoeff() >= V.rows()) return 0;
  Eigen::RowVector3d lo = V.row(F(0, 0)), hi = lo;
  for (Eigen::Index k = 0; k < F.size(); ++k) {
    const auto p = V.row(F.data()[k]);
    lo = lo.cwiseMin(p), hi = hi.cwiseMax(p);
  }
  const double diagonal = box_diagonal(lo, hi);
  const double reach = std::max(lo.cwiseAbs().maxCoeff(), hi.cwiseAbs().maxCoeff());
  if (!std::isfinite(diagonal) || !distinguishable(diagonal, reach)) return 0;
  const int e = std::ilogb(diagonal);
  if (e >= -kUnitBand && e < kUnitBand) return 0;
  // No vertex (a loose one far away, too) may leave double's range: |x| 2^k < 2^(DBL_MAX_EXP - 2).
  return std::min(-e, DBL_MAX_EXP - 2 - std::ilogb(V.cwiseAbs().maxCoeff()));
}

RowMatrixX3d scaled(const RowMatrixX3d& X, int exponent) {
  if (exponent == 0) return X;
  return X.unaryExpr([exponent](double x) { return std::ldexp(x, exponent); });
}

}  // namespace polycube::detail
