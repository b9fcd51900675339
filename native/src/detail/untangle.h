// Foldover-free maps with fixed boundary (Garanzha, Kaporin, Kudryavtseva, Protais, Ray,
// Sokolov 2021): minimize sum_t area_t ((1 - theta) |J|^2 / chi(det J) + theta (1 + det^2) /
// chi(det J)) with chi(D, eps) = (D + sqrt(eps^2 + D^2)) / 2 by L-BFGS while eps shrinks, so
// inverted triangles have finite energy at first and an infinite barrier at the end. Freed
// region grows from a few rings around the folds to the whole patch. Internal to
// Parameterization.
#pragma once

#include "detail/tutte.h"

namespace polycube::detail {

// A triangle's edge vectors e1, e2 laid flat with e1 along +x: the columns of the result.
Eigen::Matrix2d laid_flat(const Eigen::Vector3d& e1, const Eigen::Vector3d& e2);

// Per triangle the gradients of its three hat functions on the input triangle laid flat,
// (g0x, g0y, g1x, g1y, g2x, g2y), and its area; J = sum_i X_i g_i^T.
struct ReferenceTriangles {
  Eigen::Matrix<double, Eigen::Dynamic, 6, Eigen::RowMajor> grad;  // #f by 6
  Eigen::VectorXd area;                                            // #f
};

// F #f by 3, P #n by 3 input positions, uniformly scaled so that the areas are multiplied by
// area_scale (the face's area over the patch's, making det J = 1 the ideal).
ReferenceTriangles reference_triangles(const RowMatrixX3i& F, const RowMatrixX3d& P,
                                       double area_scale);

// Signed area, positive for counter-clockwise p0, p1, p2.
double triangle_area_2d(const Eigen::Vector2d& p0, const Eigen::Vector2d& p1,
                        const Eigen::Vector2d& p2);

// Triangles whose signed area in X (#n by 2) is at most min_area.
std::vector<int> folded_triangles(const RowMatrixX3i& F, const RowMatrixX2d& X, double min_area);

// Moves the free rows of X until no triangle is folded; returns how many still are.
int untangle(const RowMatrixX3i& F, const ReferenceTriangles& ref, const std::vector<char>& fixed,
             double min_area, const ParameterizationOptions::Untangle& options, RowMatrixX2d& X);

}  // namespace polycube::detail
