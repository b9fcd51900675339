#include "detail/vertex_smoother.h"

#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <tuple>

namespace polycube::detail {

double ElementQuality::element(int e) const {
  thread_local std::vector<double> c;
  c.clear();
  corners(e, c);
  return *std::min_element(c.begin(), c.end());
}

VertexSmoother::VertexSmoother(RowMatrixX3d& V, const RowMatrixXi& E, const std::vector<std::pair<int, int>>& edges,
                               ElementQuality& quality, SurfaceVertices surface)
    : V_(V), E_(E), quality_(quality), surface_(surface), elements_(V.rows()), neighbours_(V.rows()) {
  for (int e = 0; e < E.rows(); ++e) {
    for (int k = 0; k < E.cols(); ++k) elements_[E(e, k)].push_back(e);
    for (const auto& [a, b] : edges) {
      neighbours_[E(e, a)].push_back(E(e, b));
      neighbours_[E(e, b)].push_back(E(e, a));
    }
  }
  for (auto& nb : neighbours_) {
    std::sort(nb.begin(), nb.end());
    nb.erase(std::unique(nb.begin(), nb.end()), nb.end());
  }
}

bool VertexSmoother::movable(int v) const {
  if (elements_[v].empty()) return false;
  return v >= surface_.vertices || (surface_.projector && surface_.projector->movable(v));
}

Eigen::RowVector3d VertexSmoother::place(int v, const Eigen::RowVector3d& x) const {
  return v < surface_.vertices ? surface_.projector->project(v, x) : x;
}

// Worst and mean of v's elements, and all their corners into `corners` (in elements_[v]'s order).
std::pair<double, double> VertexSmoother::local(int v, std::vector<double>& corners) const {
  double worst = 1, sum = 0;
  corners.clear();
  for (int e : elements_[v]) {
    const size_t first = corners.size();
    quality_.corners(e, corners);
    const double q = std::min(1.0, *std::min_element(corners.begin() + first, corners.end()));
    worst = std::min(worst, q), sum += q;
  }
  return {worst, sum / double(elements_[v].size())};
}

double VertexSmoother::corner_sum(int v) const {
  thread_local std::vector<double> q;
  double sum = 0;
  for (int e : elements_[v]) {
    q.clear();
    quality_.corners(e, q);
    double element = 0;
    for (double x : q) element += x;
    sum += element;
  }
  return sum;
}

// A smooth minimum of the corners of v's elements (log-sum-exp, sharpness 40): its gradient
// lifts the worst corners together rather than one at a time.
double VertexSmoother::soft_min(int v) const {
  thread_local std::vector<double> q;
  q.clear();
  for (int e : elements_[v]) quality_.corners(e, q);
  const double m = std::min(1.0, *std::min_element(q.begin(), q.end()));
  constexpr double t = 40;
  double sum = 0;
  for (double x : q) sum += std::exp(-t * (x - m));
  return m - std::log(sum) / t;
}

// The neighbours' mean (on the surface: its neighbours on the surface) and the mean edge length.
std::pair<Eigen::RowVector3d, double> VertexSmoother::centre(int v) const {
  const Eigen::RowVector3d old = V_.row(v);
  Eigen::RowVector3d mean = Eigen::RowVector3d::Zero();
  double edge = 0;
  int n = 0;
  for (int u : neighbours_[v]) {
    edge += (V_.row(u) - old).norm();
    if (v >= surface_.vertices || u < surface_.vertices) mean += V_.row(u), ++n;
  }
  edge /= double(neighbours_[v].size());
  return {n ? Eigen::RowVector3d(mean / double(n)) : old, edge};
}

// The gradient of f at v by central differences, as a unit direction v can move in (on the
// surface: the projected move, tangent to the surface or arc); zero when there is none.
template <class Objective>
Eigen::RowVector3d VertexSmoother::ascent(int v, double edge, Objective f) {
  const Eigen::RowVector3d old = V_.row(v);
  Eigen::RowVector3d g;
  const double delta = 1e-4 * edge;
  for (int a = 0; a < 3; ++a) {
    V_(v, a) = old[a] + delta;
    const double up = f();
    V_(v, a) = old[a] - delta;
    g[a] = (up - f()) / (2 * delta);
    V_(v, a) = old[a];
  }
  if (!(g.norm() > 0)) return Eigen::RowVector3d::Zero();
  g.normalize();
  if (v >= surface_.vertices) return g;
  const Eigen::RowVector3d d = place(v, old + 0.01 * edge * g) - old;
  return d.norm() > 1e-6 * edge ? Eigen::RowVector3d(d.normalized()) : Eigen::RowVector3d::Zero();
}

// Candidate smoothing moves: towards the neighbours' mean, and up the corner sum's gradient,
// each at a few step lengths.
std::vector<Eigen::RowVector3d> VertexSmoother::candidates(int v) {
  const Eigen::RowVector3d old = V_.row(v);
  const auto [mean, edge] = centre(v);
  std::vector<Eigen::RowVector3d> out;
  for (double step : {1.0, 0.5, 0.25}) out.push_back(place(v, old + step * (mean - old)));
  const Eigen::RowVector3d g = ascent(v, edge, [&] { return corner_sum(v); });
  if (g.norm() > 0)
    for (double step : {0.1, 0.03, 0.01}) out.push_back(place(v, old + step * edge * g));
  return out;
}

namespace {

// A candidate position of v: the worst and the mean of v's elements there, and all their
// corners (in elements_[v]'s order).
struct Score {
  double worst = 1, mean = 0;
  std::vector<double> corners;
};

}  // namespace

// Moves v to the candidate that `better` picks, scanning in order from v's score and replacing
// the pick by each later one it prefers. A move that turns a corner non-positive that was not
// is never taken: beside an element that stays inverted whatever v does, the worst alone would
// let the others sink to its level. A pick v's elements do not fit is refused and the scan runs
// again without it: the fit is tested only on picks. False when v stays.
template <class Better>
bool VertexSmoother::settle(int v, const std::vector<Eigen::RowVector3d>& moves, Better better) {
  const Eigen::RowVector3d old = V_.row(v);
  const auto score_here = [&] {
    Score s;
    std::tie(s.worst, s.mean) = local(v, s.corners);
    return s;
  };
  const Score now = score_here();
  std::vector<Score> score(moves.size());
  std::vector<char> refused(moves.size(), 0);
  for (size_t i = 0; i < moves.size(); ++i) {
    V_.row(v) = moves[i];
    score[i] = score_here();
    for (size_t c = 0; c < now.corners.size(); ++c) refused[i] |= now.corners[c] > 0 && score[i].corners[c] <= 0;
  }
  for (;;) {
    int pick = -1;
    const Score* best = &now;
    for (size_t i = 0; i < moves.size(); ++i)
      if (!refused[i] && better(score[i], *best, now)) pick = int(i), best = &score[i];
    if (pick < 0) return keep(v, old, old);
    V_.row(v) = moves[pick];
    if (quality_.fits(v, elements_[v])) return keep(v, old, moves[pick]);
    refused[pick] = 1;
  }
}

// The candidate that keeps the worst of v's elements and raises their mean most (or raises the
// worst); false when none does.
bool VertexSmoother::improve(int v) {
  return settle(v, candidates(v), [](const Score& s, const Score& best, const Score& now) {
    return s.worst >= now.worst &&
           (s.mean > best.mean + 1e-9 || (s.worst > best.worst + 1e-12 && s.mean >= best.mean));
  });
}

// The local max-min step: up the soft minimum's gradient (and towards the neighbours' mean) at
// a few lengths, the one that raises the worst of v's elements most; false when none does.
bool VertexSmoother::raise(int v) {
  const Eigen::RowVector3d old = V_.row(v);
  const auto [mean, edge] = centre(v);
  const Eigen::RowVector3d g = ascent(v, edge, [&] { return soft_min(v); });
  std::vector<Eigen::RowVector3d> moves;
  if (g.norm() > 0)
    for (double step : {0.3, 0.1, 0.03, 0.01, 0.003}) moves.push_back(place(v, old + step * edge * g));
  for (double step : {1.0, 0.5, 0.25}) moves.push_back(place(v, old + step * (mean - old)));
  return settle(v, moves, [](const Score& s, const Score& best, const Score&) { return s.worst > best.worst + 1e-9; });
}

bool VertexSmoother::keep(int v, const Eigen::RowVector3d& old, const Eigen::RowVector3d& best) {
  V_.row(v) = best;
  if (best == old) return false;
  quality_.moved(v, elements_[v]);
  return true;
}

void VertexSmoother::sweeps(const std::vector<int>& vertices, int iterations) {
  for (int it = 0; it < iterations; ++it) {
    int moved = 0;
    for (int v : vertices) {
      heartbeat();
      if (movable(v)) moved += improve(v);
    }
    if (moved == 0) break;
  }
}

void VertexSmoother::raise_worst(const std::vector<int>& elements, double below, int rounds) {
  std::vector<double> q(elements.size());
  std::vector<char> seen(V_.rows(), 0);
  for (int round = 0; round < rounds; ++round) {
    tbb::parallel_for(0, int(elements.size()), [&](int i) { q[i] = quality_.element(elements[i]); });
    std::vector<int> bad;  // positions in `elements`
    for (int i = 0; i < int(elements.size()); ++i)
      if (q[i] < below) bad.push_back(i);
    std::sort(bad.begin(), bad.end(), [&](int a, int b) { return q[a] < q[b]; });
    std::vector<int> order;
    for (int i : bad)
      for (int k = 0; k < E_.cols(); ++k) {
        const int v = E_(elements[i], k);
        if (!seen[v] && movable(v)) seen[v] = 1, order.push_back(v);
      }
    int moved = 0;
    for (int v : order) {
      heartbeat();
      moved += raise(v), seen[v] = 0;
    }
    if (moved == 0) break;
  }
}

}  // namespace polycube::detail
