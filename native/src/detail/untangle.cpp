#include "detail/untangle.h"

#include <Eigen/Dense>
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <deque>
#include <limits>
#include <numeric>
#include <vector>

namespace polycube::detail {

namespace {

template <int d>
using Points = Eigen::Matrix<double, Eigen::Dynamic, d, Eigen::RowMajor>;
template <int d>
using Vec = Eigen::Matrix<double, d, 1>;
template <int d>
using Mat = Eigen::Matrix<double, d, d>;

// The regularized positive part of D: > 0 everywhere, -> max(D, 0) as eps -> 0. The two forms
// are equal; each avoids cancellation on its side. With its derivative, from one square root.
struct Chi {
  double value, deriv;
};

Chi chi_and_deriv(double eps, double D) {
  const double r = std::sqrt(eps * eps + D * D);
  return {D > 0 ? 0.5 * (D + r) : 0.5 * eps * eps / (r - D), 0.5 + 0.5 * D / r};
}

double chi(double eps, double D) { return chi_and_deriv(eps, D).value; }

// d det J / d J: the cofactor matrix.
Mat<2> cofactor(const Mat<2>& J) {
  Mat<2> K;
  K << J(1, 1), -J(1, 0), -J(0, 1), J(0, 0);
  return K;
}

Mat<3> cofactor(const Mat<3>& J) {
  Mat<3> K;
  K.row(0) = J.row(1).cross(J.row(2));
  K.row(1) = J.row(2).cross(J.row(0));
  K.row(2) = J.row(0).cross(J.row(1));
  return K;
}

// chi^(2/d), the shape term's denominator that makes it scale-invariant.
double shape_power(double c, int d) { return d == 2 ? c : std::cbrt(c * c); }

template <int d>
double signed_measure(const Vec<d> (&p)[d + 1]) {
  Mat<d> E;
  for (int i = 0; i < d; ++i) E.col(i) = p[i + 1] - p[0];
  return E.determinant() / (d == 2 ? 2.0 : 6.0);
}

template <int d>
std::vector<int> folded(const Simplices<d>& S, const Points<d>& X, double min_measure) {
  std::vector<int> out;
  for (int s = 0; s < S.rows(); ++s) {
    Vec<d> p[d + 1];
    for (int i = 0; i <= d; ++i) p[i] = X.row(S(s, i)).transpose();
    if (signed_measure<d>(p) <= min_measure) out.push_back(s);
  }
  return out;
}

// The free vertices and the simplices that touch them.
struct Region {
  std::vector<int> var;  // #n variable index (coordinates at d var .. d var + d - 1), -1 when held
  std::vector<int> simplices;
  int vars = 0;
};

// ============================================================================================
// The energy on a region, with the held vertices at their rows of X.
// ============================================================================================

template <int d>
class Energy {
 public:
  double eps = 1.0;

  // The region's simplices copied out once (variable ids, held corners' positions, hat
  // gradients, measure), so that each of the many evaluations reads them in order rather than
  // through S, region.var and ref at scattered rows: the same arithmetic, less memory traffic.
  Energy(const Simplices<d>& S, const ReferenceSimplices<d>& ref, const Region& region,
         const Points<d>& X, double theta, double eps0 = 1.0)
      : eps(eps0), theta_(theta) {
    simplices_.reserve(region.simplices.size());
    for (int s : region.simplices) {
      Simplex p;
      for (int i = 0; i <= d; ++i) {
        p.var[i] = region.var[S(s, i)];
        p.held[i] = X.row(S(s, i)).transpose();
        p.grad[i] = ref.grad.row(s).template segment<d>(d * i).transpose();
      }
      p.measure = ref.measure[s];
      simplices_.push_back(p);
    }
    // Each variable's (simplex, corner) slots in simplex order: the gradient sums them in that
    // order, so that it is the same whatever the threads.
    start_.assign(region.vars + 1, 0);
    for (const Simplex& p : simplices_)
      for (int i = 0; i <= d; ++i)
        if (p.var[i] >= 0) ++start_[p.var[i] + 1];
    for (int v = 0; v < region.vars; ++v) start_[v + 1] += start_[v];
    slots_.resize(start_.back());
    std::vector<int> next(start_.begin(), start_.end() - 1);
    for (size_t k = 0; k < simplices_.size(); ++k)
      for (int i = 0; i <= d; ++i)
        if (simplices_[k].var[i] >= 0) slots_[next[simplices_[k].var[i]]++] = int((d + 1) * k + i);
    energy_.resize(simplices_.size());
    corner_grad_.resize(d * (d + 1) * simplices_.size());
  }

  // The energy and its gradient g: per simplex in parallel, then per variable.
  double operator()(const Eigen::VectorXd& x, Eigen::VectorXd& g) const {
    tbb::parallel_for(tbb::blocked_range<size_t>(0, simplices_.size(), 512), [&](const tbb::blocked_range<size_t>& r) {
      for (size_t k = r.begin(); k < r.end(); ++k) {
        const Simplex& p = simplices_[k];
        const Mat<d> J = jacobian(x, p);
        const double det = J.determinant();
        const Mat<d> K = cofactor(J);
        const auto [c1, c2] = chi_and_deriv(eps, det);
        const double cp = shape_power(c1, d);
        const double f = J.squaredNorm() / cp, h = (1 + det * det) / c1;
        energy_[k] = ((1 - theta_) * f + theta_ * h) * p.measure;
        const Mat<d> dJ = p.measure * ((1 - theta_) * (2 * J / cp - (2.0 / d) * f * c2 / c1 * K) +
                                       theta_ * (2 * det - h * c2) / c1 * K);
        for (int i = 0; i <= d; ++i) corner_grad_.segment<d>(d * ((d + 1) * k + i)) = dJ * p.grad[i];
      }
    });
    g.resize(x.size());
    const int vars = int(start_.size()) - 1;
    tbb::parallel_for(tbb::blocked_range<int>(0, vars, 1024), [&](const tbb::blocked_range<int>& r) {
      for (int v = r.begin(); v < r.end(); ++v) {
        Vec<d> sum = Vec<d>::Zero();
        for (int k = start_[v]; k < start_[v + 1]; ++k) sum += corner_grad_.segment<d>(d * slots_[k]);
        g.segment<d>(d * v) = sum;
      }
    });
    return std::accumulate(energy_.begin(), energy_.end(), 0.0);
  }

  double min_det(const Eigen::VectorXd& x) const {
    double m = std::numeric_limits<double>::infinity();
    for (const Simplex& p : simplices_) m = std::min(m, jacobian(x, p).determinant());
    return m;
  }

  int folded(const Eigen::VectorXd& x, double min_measure) const {
    int n = 0;
    for (const Simplex& p : simplices_) {
      Vec<d> q[d + 1];
      for (int i = 0; i <= d; ++i) q[i] = position(x, p, i);
      n += signed_measure<d>(q) <= min_measure;
    }
    return n;
  }

 private:
  struct Simplex {
    int var[d + 1];      // variable index of each corner, -1 when held
    Vec<d> held[d + 1];  // the corner's position when held
    Vec<d> grad[d + 1];  // hat-function gradients of the reference simplex
    double measure;
  };

  static Vec<d> position(const Eigen::VectorXd& x, const Simplex& p, int i) {
    return p.var[i] >= 0 ? Vec<d>(x.segment<d>(d * p.var[i])) : p.held[i];
  }

  static Mat<d> jacobian(const Eigen::VectorXd& x, const Simplex& p) {
    Mat<d> J = Mat<d>::Zero();
    for (int i = 0; i <= d; ++i) J += position(x, p, i) * p.grad[i].transpose();
    return J;
  }

  double theta_;
  std::vector<Simplex> simplices_;
  std::vector<int> start_, slots_;      // per variable its slots (d + 1) * simplex + corner
  mutable std::vector<double> energy_;  // per simplex, of the last evaluation
  mutable Eigen::VectorXd corner_grad_; // per slot, d coordinates
};

// Limited-memory BFGS with Armijo backtracking; stops after max_iter or once a step lowers the
// energy by less than tolerance * |E|.
template <class Energy>
void lbfgs(const Energy& energy, Eigen::VectorXd& x, int max_iter, double first_step, double tolerance,
           const Heartbeat& heartbeat) {
  constexpr int kMemory = 7;
  std::deque<Eigen::VectorXd> S, Y;
  std::deque<double> SY;  // S[i].dot(Y[i]), which both loops divide by
  Eigen::VectorXd g, gn;
  double fx = energy(x, g);
  for (int it = 0; it < max_iter; ++it) {
    heartbeat();
    Eigen::VectorXd d = -g;
    std::vector<double> alpha(S.size());
    for (int i = int(S.size()) - 1; i >= 0; --i) {
      alpha[i] = S[i].dot(d) / SY[i];
      d -= alpha[i] * Y[i];
    }
    d *= S.empty() ? first_step / std::max(g.lpNorm<Eigen::Infinity>(), 1e-300)
                   : SY.back() / Y.back().squaredNorm();
    for (size_t i = 0; i < S.size(); ++i) d += (alpha[i] - Y[i].dot(d) / SY[i]) * S[i];
    double slope = g.dot(d);
    if (!(slope < 0)) {  // lost descent: restart from steepest descent
      S.clear(), Y.clear(), SY.clear();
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
    const double sy = s.dot(y);
    if (sy > 1e-12 * s.norm() * y.norm()) {
      S.push_back(std::move(s)), Y.push_back(std::move(y)), SY.push_back(sy);
      if (int(S.size()) > kMemory) S.pop_front(), Y.pop_front(), SY.pop_front();
    }
    const double decrease = fx - fn;
    x = std::move(xn), g = gn, fx = fn;
    if (decrease <= tolerance * std::abs(fx)) return;
  }
}

// The smallest eps: chi is then the plain barrier wherever det J is not tiny.
constexpr double kEpsFloor = 1e-9;
// While untangling, L-BFGS runs until one step lowers the energy by less than this, relatively.
constexpr double kStall = 1e-12;

template <int d>
Eigen::VectorXd gather(const Region& region, const Points<d>& X) {
  Eigen::VectorXd x(d * region.vars);
  for (int v = 0; v < int(region.var.size()); ++v)
    if (region.var[v] >= 0) x.segment<d>(d * region.var[v]) = X.row(v).transpose();
  return x;
}

template <int d>
void scatter(const Region& region, const Eigen::VectorXd& x, Points<d>& X) {
  for (int v = 0; v < int(region.var.size()); ++v)
    if (region.var[v] >= 0) X.row(v) = x.segment<d>(d * region.var[v]).transpose();
}

// A tenth of the region's mean reference edge: the length of the first, steepest-descent step.
template <int d>
double first_step(const ReferenceSimplices<d>& ref, const Region& region) {
  double measure = 0;
  for (int s : region.simplices) measure += ref.measure[s];
  return 0.1 * std::pow(measure / double(region.simplices.size()), 1.0 / d);
}

bool stopped(const std::atomic<bool>* stop) { return stop && stop->load(std::memory_order_relaxed); }

// The eps schedule of the paper: shrink eps with the relative energy decrease, down to
// kEpsFloor once every det J clears it.
template <int d>
bool untangle_region(const Simplices<d>& S, const ReferenceSimplices<d>& ref, const Region& region,
                     double min_measure, const UntangleOptions& o,
                     const std::atomic<bool>* stop, Points<d>& X) {
  Energy<d> energy(S, ref, region, X, o.theta);
  Eigen::VectorXd x = gather<d>(region, X);
  const double step = first_step<d>(ref, region);

  double det_min = energy.min_det(x);
  energy.eps = std::sqrt(1e-12 + std::pow(o.eps_scale * std::min(det_min, 0.0), 2));
  Eigen::VectorXd g;
  bool ok = false;
  double best = det_min;
  int fewest = energy.folded(x, min_measure);
  for (int outer = 0, risen = 0, dropped = 0; outer < o.max_outer && !stopped(stop); ++outer) {
    const double E_prev = energy(x, g);
    lbfgs(energy, x, o.max_inner, step, kStall, o.heartbeat);
    const double E = energy(x, g);
    det_min = energy.min_det(x);
    const double sigma = std::max(1 - E / E_prev, 0.1);
    const double mu = (1 - sigma) * chi(energy.eps, det_min);
    energy.eps = det_min < mu ? std::max(kEpsFloor, 2 * std::sqrt(mu * (mu - det_min))) : kEpsFloor;
    const int folds = energy.folded(x, min_measure);
    ok = det_min > 0 && folds == 0;
    if (ok && std::abs(E_prev - E) / E < o.energy_tolerance) break;
    if (det_min > best + 0.01 * std::abs(best)) best = det_min, risen = outer;
    if (folds < fewest) fewest = folds, dropped = outer;
    if (o.stall > 0 && !ok && (outer - risen >= o.stall || outer - dropped >= o.stall)) break;
  }
  scatter<d>(region, x, X);
  return ok;
}

// Vertices of the seed simplices grown by `rings` rings; free ones become variables.
template <int d>
Region grow_region(const Simplices<d>& S, const std::vector<std::vector<int>>& vertex_simplices,
                   const std::vector<char>& fixed, const std::vector<int>& seeds, int rings) {
  const int n = int(fixed.size());
  std::vector<char> in(n, 0);
  std::vector<int> frontier;
  for (int s : seeds)
    for (int i = 0; i <= d; ++i)
      if (!in[S(s, i)]) in[S(s, i)] = 1, frontier.push_back(S(s, i));
  for (int r = 0; r < rings && !frontier.empty(); ++r) {
    std::vector<int> next;
    for (int v : frontier)
      for (int s : vertex_simplices[v])
        for (int i = 0; i <= d; ++i)
          if (!in[S(s, i)]) in[S(s, i)] = 1, next.push_back(S(s, i));
    frontier = std::move(next);
  }
  Region region;
  region.var.assign(n, -1);
  for (int v = 0; v < n; ++v)
    if (in[v] && !fixed[v]) region.var[v] = region.vars++;
  std::vector<char> taken(S.rows(), 0);
  for (int v = 0; v < n; ++v)
    if (region.var[v] >= 0)
      for (int s : vertex_simplices[v])
        if (!taken[s]) taken[s] = 1, region.simplices.push_back(s);
  return region;
}

template <int d>
int untangle_simplices(const Simplices<d>& S, const ReferenceSimplices<d>& ref, const std::vector<char>& fixed,
                       double min_measure, const UntangleOptions& options,
                       const std::atomic<bool>* stop, Points<d>& X) {
  std::vector<int> folds = folded<d>(S, X, min_measure);
  if (folds.empty()) return 0;
  std::vector<std::vector<int>> vertex_simplices(fixed.size());
  for (int s = 0; s < S.rows(); ++s)
    for (int i = 0; i <= d; ++i) vertex_simplices[S(s, i)].push_back(s);
  const int free_vertices = int(std::count(fixed.begin(), fixed.end(), 0));
  for (long rings = options.rings;; rings *= 4) {
    const Region region = grow_region<d>(S, vertex_simplices, fixed, folds, int(std::min(rings, 1L << 30)));
    if (region.vars == 0) return int(folds.size());  // folds among held vertices only
    untangle_region<d>(S, ref, region, min_measure, options, stop, X);
    folds = folded<d>(S, X, min_measure);
    if (folds.empty() || region.vars == free_vertices || stopped(stop)) return int(folds.size());
  }
}

// Every free vertex a variable, every simplex in the energy.
template <int d>
Region whole(const Simplices<d>& S, const std::vector<char>& fixed) {
  Region region;
  region.var.assign(fixed.size(), -1);
  for (size_t v = 0; v < fixed.size(); ++v)
    if (!fixed[v]) region.var[v] = region.vars++;
  region.simplices.resize(S.rows());
  for (int s = 0; s < S.rows(); ++s) region.simplices[s] = s;
  return region;
}

// From a foldover-free X no eps schedule is needed: with the plain barrier a step that folds
// has an energy far beyond the Armijo bound, so the line search never takes one.
template <int d>
int relax_simplices(const Simplices<d>& S, const ReferenceSimplices<d>& ref, const std::vector<char>& fixed,
                    double min_measure, const RelaxOptions& o, Points<d>& X) {
  const Region region = whole<d>(S, fixed);
  const Energy<d> energy(S, ref, region, X, o.theta, kEpsFloor);
  Eigen::VectorXd x = gather<d>(region, X);
  if (region.vars > 0 && energy.folded(x, min_measure) == 0) {
    lbfgs(energy, x, o.iterations, first_step<d>(ref, region), o.tolerance, o.heartbeat);
    if (energy.folded(x, min_measure) == 0) scatter<d>(region, x, X);  // the barrier's guarantee, checked
  }
  return int(folded<d>(S, X, min_measure).size());
}

// Hat-function gradients from the reference edge matrix M (columns p_i - p_0, i = 1..d).
template <int d>
void set_reference(ReferenceSimplices<d>& ref, int s, const Mat<d>& M) {
  const Mat<d> Mi = M.inverse();  // rows: gradients of hat functions 1..d
  ref.grad.row(s).template segment<d>(0) = -Mi.colwise().sum();
  for (int i = 0; i < d; ++i) ref.grad.row(s).template segment<d>(d * (i + 1)) = Mi.row(i);
  ref.measure[s] = M.determinant() / (d == 2 ? 2.0 : 6.0);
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
  ref.measure.resize(F.rows());
  const double s = std::sqrt(area_scale);
  for (int t = 0; t < F.rows(); ++t) {
    const Eigen::Vector3d e1 = s * (P.row(F(t, 1)) - P.row(F(t, 0))).transpose();
    const Eigen::Vector3d e2 = s * (P.row(F(t, 2)) - P.row(F(t, 0))).transpose();
    set_reference<2>(ref, t, laid_flat(e1, e2));
  }
  return ref;
}

ReferenceTets reference_tets(const Simplices<3>& T, const RowMatrixX3d& P, double volume_scale) {
  ReferenceTets ref;
  ref.grad.resize(T.rows(), 12);
  ref.measure.resize(T.rows());
  const double s = std::cbrt(volume_scale);
  for (int t = 0; t < T.rows(); ++t) {
    Mat<3> M;
    for (int i = 0; i < 3; ++i) M.col(i) = s * (P.row(T(t, i + 1)) - P.row(T(t, 0))).transpose();
    set_reference<3>(ref, t, M);
  }
  return ref;
}

double triangle_area_2d(const Eigen::Vector2d& p0, const Eigen::Vector2d& p1,
                        const Eigen::Vector2d& p2) {
  const Vec<2> p[3] = {p0, p1, p2};
  return signed_measure<2>(p);
}

double tet_volume(const Eigen::Vector3d& p0, const Eigen::Vector3d& p1, const Eigen::Vector3d& p2,
                  const Eigen::Vector3d& p3) {
  const Vec<3> p[4] = {p0, p1, p2, p3};
  return signed_measure<3>(p);
}

std::vector<int> folded_triangles(const RowMatrixX3i& F, const RowMatrixX2d& X, double min_area) {
  return folded<2>(F, X, min_area);
}

std::vector<int> folded_tets(const Simplices<3>& T, const RowMatrixX3d& X, double min_volume) {
  return folded<3>(T, X, min_volume);
}

int untangle(const RowMatrixX3i& F, const ReferenceTriangles& ref, const std::vector<char>& fixed,
             double min_area, const UntangleOptions& options, RowMatrixX2d& X,
             const std::atomic<bool>* stop) {
  return untangle_simplices<2>(F, ref, fixed, min_area, options, stop, X);
}

int untangle(const Simplices<3>& T, const ReferenceTets& ref, const std::vector<char>& fixed,
             double min_volume, const UntangleOptions& options, RowMatrixX3d& X) {
  return untangle_simplices<3>(T, ref, fixed, min_volume, options, nullptr, X);
}

int relax(const RowMatrixX3i& F, const ReferenceTriangles& ref, const std::vector<char>& fixed, double min_area,
          const RelaxOptions& options, RowMatrixX2d& X) {
  return relax_simplices<2>(F, ref, fixed, min_area, options, X);
}

}  // namespace polycube::detail
