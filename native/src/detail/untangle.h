// Foldover-free maps with fixed boundary (Garanzha, Kaporin, Kudryavtseva, Protais, Ray,
// Sokolov 2021), for triangles in the plane and tetrahedra in space: minimize
// sum_s vol_s ((1 - theta) |J|^2 / chi(det J)^(2/d) + theta (1 + det^2) / chi(det J)) with
// chi(D, eps) = (D + sqrt(eps^2 + D^2)) / 2 by L-BFGS while eps shrinks, so inverted simplices
// have finite energy at first and an infinite barrier at the end. The freed region grows from a
// few rings around the folds to every free vertex. Internal to Parameterization (d = 2) and
// HexMesh (d = 3: the hexes' corner tetrahedra).
#pragma once

#include "detail/tutte.h"

#include <atomic>

namespace polycube::detail {

// d + 1 vertex ids per row: RowMatrixX3i for triangles, 4 columns for tetrahedra.
template <int d>
using Simplices = Eigen::Matrix<int, Eigen::Dynamic, d + 1, Eigen::RowMajor>;

// A triangle's edge vectors e1, e2 laid flat with e1 along +x: the columns of the result.
Eigen::Matrix2d laid_flat(const Eigen::Vector3d& e1, const Eigen::Vector3d& e2);

// Per simplex the gradients of its d + 1 hat functions on the reference simplex,
// (g0, g1, ..., gd) with d coordinates each, and its measure (area, volume); J = sum_i X_i g_i^T.
template <int d>
struct ReferenceSimplices {
  Eigen::Matrix<double, Eigen::Dynamic, d * (d + 1), Eigen::RowMajor> grad;  // #s by d(d+1)
  Eigen::VectorXd measure;                                                   // #s
};
using ReferenceTriangles = ReferenceSimplices<2>;
using ReferenceTets = ReferenceSimplices<3>;

// F #f by 3, P #n by 3 input positions, uniformly scaled so that the areas are multiplied by
// area_scale (the face's area over the patch's, making det J = 1 the ideal). Triangles laid flat.
ReferenceTriangles reference_triangles(const RowMatrixX3i& F, const RowMatrixX3d& P,
                                       double area_scale);
// T #t by 4 positively oriented, P #n by 3; volumes multiplied by volume_scale.
ReferenceTets reference_tets(const Simplices<3>& T, const RowMatrixX3d& P, double volume_scale);

// Signed area, positive for counter-clockwise p0, p1, p2.
double triangle_area_2d(const Eigen::Vector2d& p0, const Eigen::Vector2d& p1,
                        const Eigen::Vector2d& p2);
// Signed volume, positive when (p1 - p0, p2 - p0, p3 - p0) is right-handed.
double tet_volume(const Eigen::Vector3d& p0, const Eigen::Vector3d& p1, const Eigen::Vector3d& p2,
                  const Eigen::Vector3d& p3);

// Triangles whose signed area in X (#n by 2) is at most min_area.
std::vector<int> folded_triangles(const RowMatrixX3i& F, const RowMatrixX2d& X, double min_area);
// Tetrahedra whose signed volume in X (#n by 3) is at most min_volume.
std::vector<int> folded_tets(const Simplices<3>& T, const RowMatrixX3d& X, double min_volume);

// Moves the free rows of X until no triangle is folded; returns how many still are. Gives up
// where it got once *stop is set (looked at between epsilon updates), when stop is given.
int untangle(const RowMatrixX3i& F, const ReferenceTriangles& ref, const std::vector<char>& fixed,
             double min_area, const UntangleOptions& options, RowMatrixX2d& X,
             const std::atomic<bool>* stop = nullptr);
// The same for tetrahedra in space.
int untangle(const Simplices<3>& T, const ReferenceTets& ref, const std::vector<char>& fixed,
             double min_volume, const UntangleOptions& options, RowMatrixX3d& X);

// The barrier energy minimized over all free vertices of a foldover-free X (not only around
// folds): lowers the distortion of a Tutte start. One L-BFGS run on the plain barrier, bounded
// by `options`; X stays as it was if it is folded, before or after. Returns the folded count.
int relax(const RowMatrixX3i& F, const ReferenceTriangles& ref, const std::vector<char>& fixed, double min_area,
          const RelaxOptions& options, RowMatrixX2d& X);

}  // namespace polycube::detail
