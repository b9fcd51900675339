// Fixed-boundary Tutte / harmonic map of one patch: every free vertex a convex combination of
// its neighbours with positive weights. Bijective when the fixed vertices form one convex loop
// and no edge joins two of them (Floater 2003); otherwise only a starting point for untangling.
// Internal to Parameterization.
#pragma once

#include "polycube/types.h"

#include <vector>

namespace polycube::detail {

using RowMatrixX2d = Eigen::Matrix<double, Eigen::Dynamic, 2, Eigen::RowMajor>;

// The edge weights, set from ParameterizationOptions (weights, cotangent_floor: the defaults).
struct TutteOptions {
  bool cotangent;          // cotangent weights of P, each edge's clamped to >= cotangent_floor;
                           // false: uniform weights
  double cotangent_floor;
};

// F  #f by 3 triangles of the patch (local vertex ids)
// P  #n by 3 input positions (for the cotangent weights)
// fixed  #n flags; X  #n by 2: fixed rows are read, free rows are written
void tutte_map(const RowMatrixX3i& F, const RowMatrixX3d& P, const std::vector<char>& fixed,
               const TutteOptions& options, RowMatrixX2d& X);

}  // namespace polycube::detail
