#include "detail/untangle.h"

#include <Eigen/Dense>

#include <algorithm>
#include <cmath>
#include <deque>
#include <limits>

namespace polycube::detail {

namespace {

// The regularized positive part of D: > 0 everywhere, -> max(D, 0) as eps -> 0. The two forms
// are equal; each avoids cancellation on its side.
double chi(double eps, double D) {
  const double r = std::sqrt(eps * eps + D * D);
  return D > 0 ? 0.5 * (D + r) : 0.5 * eps * eps / (r - D);
}

double chi_deriv(double eps, double D) { return 0.5 + 0.5 * D / std::sqrt(eps * eps + D * D); }

// The free vertices and the triangles that touch them.
struct Region {
  std::vector<int> var;   // #n variable index (x at 2 var, y at 2 var + 1), -1 when held
  std::vector<int> tris;
  int vars = 0;
};

// ============================================================================================
// The energy on a region, with the held vertices at their rows of X.
// ============================================================================================

struct Energy {
  const RowMatrixX3i& F;
  const ReferenceTriangles& ref;
  const Region& region;
  const RowMatrixX2d& X;
  double theta;
  double eps = 1.0;

  Eigen::Vector2d position(const Eigen::VectorXd& x, int v) const {
    const int k = region.var[v];
    return k >= 0 ? Eigen::Vector2d(x[2 * k], x[2 * k + 1]) : Eigen::Vector2d(X.row(v));
  }

  Eigen::Matrix2d jacobian(const Eigen::VectorXd& x, int t) const {
    Eigen::Matrix2d J = Eigen::Matrix2d::Zero();
    for (int i = 0; i < 3; ++i)
      J += position(x, F(t, i)) * Eigen::RowVector2d(ref.grad(t, 2 * i), ref.grad(t, 2 * i + 1));
    return J;
  }

  double operator()(const Eigen::VectorXd& x, Eigen::VectorXd& g) const {
    g.setZero(x.size());
    double E = 0;
    for (int t : region.tris) {
      const Eigen::Matrix2d J = jacobian(x, t);
      const double det = J.determinant();
      Eigen::Matrix2d K;  // d det / d J
      K << J(1, 1), -J(1, 0), -J(0, 1), J(0, 0);
      const double c1 = chi(eps, det), c2 = chi_deriv(eps, det);
      const double f = J.squaredNorm() / c1, h = (1 + det * det) / c1;
      E += ((1 - theta) * f + theta * h) * ref.area[t];
      const Eigen::Matrix2d dJ =
          ref.area[t] * ((1 - theta) * (2 * J - f * c2 * K) + theta * (2 * det - h * c2) * K) / c1;
      for (int i = 0; i < 3; ++i) {
        const int k = region.var[F(t, i)];
        if (k < 0) continue;
        g.segment<2>(2 * k) += dJ * Eigen::Vector2d(ref.grad(t, 2 * i), ref.grad(t, 2 * i + 1));
      }
    }
    return E;
  }

  double min_det(const Eigen::VectorXd& x) const {
    double m = std::numeric_limits<double>::infinity();
    for (int t : region.tris) m = std::min(m, jacobian(x, t).determinant());
    return m;
  }
};

// Limited-memory BFGS with Armijo backtracking; stops on stalled decrease or max_iter.
void lbfgs(const Energy& energy, Eigen::VectorXd& x, int max_iter, double first_step) {
  constexpr int kMemory = 7;
  std::deque<Eigen::VectorXd> S, Y;
  Eigen::VectorXd g, gn;
  double fx = energy(x, g);
  for (int it = 0; it < max_iter; ++it) {
    Eigen::VectorXd d = -g;
    std::vector<double> alpha(S.size());
    for (int i = int(S.size()) - 1; i >= 0; --i) {
      alpha[i] = S[i].dot(d) / S[i].dot(Y[i]);
      d -= alpha[i] * Y[i];
    }
    d *= S.empty() ? first_step / std::max(g.lpNorm<Eigen::Infinity>(), 1e-300)
                   : S.back().dot(Y.back()) / Y.back().squaredNorm();
    for (size_t i = 0; i < S.size(); ++i) d += (alpha[i] - Y[i].dot(d) / S[i].dot(Y[i])) * S[i];
    double slope = g.dot(d);
    if (!(slope < 0)) {  // lost descent: restart from steepest descent
      S.clear(), Y.clear();
      d = -g * (first_step / std::max(g.lpNorm<Eigen::Infinity>(), 1e-300));
      slope = g.dot(d);
    }
    double step = 1, fn = 0;
    Eigen::VectorXd xn;
    for (int ls = 0;; ++ls) {
      xn = x + step * d;
      fn = energy(xn, gn);
      if (fn <= fx + 1e-4 * step * slope) break;
      if (ls == 40) return;
      step *= 0.5;
    }
    Eigen::VectorXd s = xn - x, y = gn - g;
    if (s.dot(y) > 1e-12 * s.norm() * y.norm()) {
      S.push_back(std::move(s)), Y.push_back(std::move(y));
      if (int(S.size()) > kMemory) S.pop_front(), Y.pop_front();
    }
    const double decrease = fx - fn;
    x = std::move(xn), g = gn, fx = fn;
    if (decrease <= 1e-12 * std::abs(fx)) return;
  }
}

// The eps schedule of the paper: shrink eps with the relative energy decrease, down to 1e-9
// once every det J clears it (then chi is the plain barrier).
bool untangle_region(const RowMatrixX3i& F, const ReferenceTriangles& ref, const Region& region,
                     double min_area, const ParameterizationOptions::Untangle& o,
                     RowMatrixX2d& X) {
  Energy energy{F, ref, region, X, o.theta};
  Eigen::VectorXd x(2 * region.vars);
  for (int v = 0; v < int(region.var.size()); ++v)
    if (region.var[v] >= 0) x.segment<2>(2 * region.var[v]) = X.row(v).transpose();
  double area = 0;
  for (int t : region.tris) area += ref.area[t];
  const double first_step = 0.1 * std::sqrt(area / double(region.tris.size()));

  auto folded = [&] {
    for (int t : region.tris)
      if (triangle_area_2d(energy.position(x, F(t, 0)), energy.position(x, F(t, 1)),
                      energy.position(x, F(t, 2))) <= min_area)
        return true;
    return false;
  };

  double det_min = energy.min_det(x);
  energy.eps = std::sqrt(1e-12 + std::pow(std::min(det_min, 0.0), 2));
  Eigen::VectorXd g;
  bool ok = false;
  for (int outer = 0; outer < o.max_outer; ++outer) {
    const double E_prev = energy(x, g);
    lbfgs(energy, x, o.max_inner, first_step);
    const double E = energy(x, g);
    det_min = energy.min_det(x);
    const double sigma = std::max(1 - E / E_prev, 0.1);
    const double mu = (1 - sigma) * chi(energy.eps, det_min);
    energy.eps = det_min < mu ? std::max(1e-9, 2 * std::sqrt(mu * (mu - det_min))) : 1e-9;
    ok = det_min > 0 && !folded();
    if (ok && std::abs(E_prev - E) / E < o.energy_tolerance) break;
  }
  for (int v = 0; v < int(region.var.size()); ++v)
    if (region.var[v] >= 0) X.row(v) = x.segment<2>(2 * region.var[v]).transpose();
  return ok;
}

// Vertices of the seed triangles grown by `rings` rings; free ones become variables.
Region grow_region(const RowMatrixX3i& F, const std::vector<std::vector<int>>& vertex_tris,
                   const std::vector<char>& fixed, const std::vector<int>& seeds, int rings) {
  const int n = int(fixed.size());
  std::vector<char> in(n, 0);
  std::vector<int> frontier;
  for (int t : seeds)
    for (int i = 0; i < 3; ++i)
      if (!in[F(t, i)]) in[F(t, i)] = 1, frontier.push_back(F(t, i));
  for (int r = 0; r < rings && !frontier.empty(); ++r) {
    std::vector<int> next;
    for (int v : frontier)
      for (int t : vertex_tris[v])
        for (int i = 0; i < 3; ++i)
          if (!in[F(t, i)]) in[F(t, i)] = 1, next.push_back(F(t, i));
    frontier = std::move(next);
  }
  Region region;
  region.var.assign(n, -1);
  for (int v = 0; v < n; ++v)
    if (in[v] && !fixed[v]) region.var[v] = region.vars++;
  std::vector<char> taken(F.rows(), 0);
  for (int v = 0; v < n; ++v)
    if (region.var[v] >= 0)
      for (int t : vertex_tris[v])
        if (!taken[t]) taken[t] = 1, region.tris.push_back(t);
  return region;
}

}  // namespace

Eigen::Matrix2d laid_flat(const Eigen::Vector3d& e1, const Eigen::Vector3d& e2) {
  const double l = e1.norm();
  Eigen::Matrix2d M;
  M << l, e1.dot(e2) / l, 0, e1.cross(e2).norm() / l;
  return M;
}

ReferenceTriangles reference_triangles(const RowMatrixX3i& F, const RowMatrixX3d& P,
                                       double area_scale) {
  ReferenceTriangles ref;
  ref.grad.resize(F.rows(), 6);
  ref.area.resize(F.rows());
  const double s = std::sqrt(area_scale);
  for (int t = 0; t < F.rows(); ++t) {
    const Eigen::Vector3d e1 = s * (P.row(F(t, 1)) - P.row(F(t, 0))).transpose();
    const Eigen::Vector3d e2 = s * (P.row(F(t, 2)) - P.row(F(t, 0))).transpose();
    const Eigen::Matrix2d M = laid_flat(e1, e2);
    const Eigen::Matrix2d Mi = M.inverse();  // rows: gradients of hat functions 1 and 2
    ref.grad.row(t) << -Mi.row(0) - Mi.row(1), Mi.row(0), Mi.row(1);
    ref.area[t] = 0.5 * M.determinant();
  }
  return ref;
}

double triangle_area_2d(const Eigen::Vector2d& p0, const Eigen::Vector2d& p1,
                        const Eigen::Vector2d& p2) {
  const Eigen::Vector2d a = p1 - p0, b = p2 - p0;
  return 0.5 * (a.x() * b.y() - a.y() * b.x());
}

std::vector<int> folded_triangles(const RowMatrixX3i& F, const RowMatrixX2d& X, double min_area) {
  std::vector<int> out;
  for (int t = 0; t < F.rows(); ++t)
    if (triangle_area_2d(X.row(F(t, 0)), X.row(F(t, 1)), X.row(F(t, 2))) <= min_area) out.push_back(t);
  return out;
}

int untangle(const RowMatrixX3i& F, const ReferenceTriangles& ref, const std::vector<char>& fixed,
             double min_area, const ParameterizationOptions::Untangle& options, RowMatrixX2d& X) {
  std::vector<int> folds = folded_triangles(F, X, min_area);
  if (folds.empty()) return 0;
  std::vector<std::vector<int>> vertex_tris(fixed.size());
  for (int t = 0; t < F.rows(); ++t)
    for (int i = 0; i < 3; ++i) vertex_tris[F(t, i)].push_back(t);
  const int free_vertices = int(std::count(fixed.begin(), fixed.end(), 0));
  for (long rings = options.rings;; rings *= 4) {
    const Region region = grow_region(F, vertex_tris, fixed, folds, int(std::min(rings, 1L << 30)));
    if (region.vars == 0) return int(folds.size());  // folds among held vertices only
    untangle_region(F, ref, region, min_area, options, X);
    folds = folded_triangles(F, X, min_area);
    if (folds.empty() || region.vars == free_vertices) return int(folds.size());
  }
}

}  // namespace polycube::detail
