// Meshes of any finite scale. The stages that compute in world units (areas, volumes, squared
// and fourth powers of lengths) take their mesh times 2^unit_exponent, so that its extent is of
// order 1, and scale what they return in world units back by the inverse power. Scaling by a
// power of two is exact, and a mesh of ordinary size (exponent 0) is neither copied nor changed,
// so its results are bit for bit those of an unscaled run.
#pragma once

#include "polycube/types.h"

namespace polycube::detail {

// Extents within [2^-kUnitBand, 2^kUnitBand] are left as they are.
constexpr int kUnitBand = 20;

// k such that V * 2^k has a surface (the vertices of F's triangles) whose bounding-box diagonal
// lies in [1, 2); 0 when it lies within the band already, or when V holds a non-finite value, F
// an index out of range, or the surface an extent beyond double's range or too small to tell
// its vertices apart (the checks report those on V as given).
// k is capped so that no row of V overflows, and 0 for V * 2^k: nested stages scale once.
int unit_exponent(const RowMatrixX3d& V, const RowMatrixX3i& F);

// X * 2^exponent (std::ldexp per entry); X itself when exponent is 0.
RowMatrixX3d scaled(const RowMatrixX3d& X, int exponent);

// An extent (bounding-box diagonal) below this fraction of the coordinates' magnitude leaves
// too few of their digits to tell the vertices apart (a subnormal magnitude counts as the
// smallest normal one: it has fewer digits still).
constexpr double kMinRelativeExtent = 1e-9;
bool distinguishable(double extent, double reach);

// The diagonal of the box [lo, hi] (finite corners) without overflow or underflow in its
// squares: +inf only when the diagonal itself exceeds the largest double.
double box_diagonal(const Eigen::RowVector3d& lo, const Eigen::RowVector3d& hi);

}  // namespace polycube::detail
