#include "detail/difference_qp.h"
#include "detail/require.h"

#include <optimization.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>
#include <tuple>
#include <utility>

namespace polycube::detail {

namespace {

// Rows within this (local units, i.e. fractions of the bbox diagonal) count as satisfied.
constexpr double kFeasible = 1e-12;
// IPM rows with at most this slack are taken as active when polishing.
constexpr double kActive = 1e-6;

double slack(const DifferenceRow& r, const Eigen::VectorXd& x) {
  return x[r.i] - x[r.j] - r.lower;
}

// ============================================================================================
// Positive cycles
// ============================================================================================

struct Edge {
  int from, to;
  double weight;
  int row;
};

std::vector<Edge> constraint_edges(const std::vector<DifferenceRow>& rows) {
  std::vector<Edge> edges;
  edges.reserve(2 * rows.size());
  for (int k = 0; k < int(rows.size()); ++k) {
    const DifferenceRow& r = rows[k];
    edges.push_back({r.j, r.i, r.lower, k});  // x_i >= x_j + lower
    if (r.equal) edges.push_back({r.i, r.j, -r.lower, k});
  }
  return edges;
}

// Walks the predecessor chain from v, which lies on or behind a positive cycle, and returns
// the cycle's rows.
std::vector<int> cycle_rows(int v, const std::vector<int>& pred_edge, const std::vector<Edge>& edges) {
  const int n = int(pred_edge.size());
  for (int step = 0; step < n; ++step) {  // n steps back: surely on the cycle
    POLYCUBE_REQUIRE(pred_edge[v] >= 0, "Bellman-Ford chain without a cycle");
    v = edges[pred_edge[v]].from;
  }
  std::vector<int> rows;
  int u = v;
  do {
    rows.push_back(edges[pred_edge[u]].row);
    u = edges[pred_edge[u]].from;
  } while (u != v);
  std::reverse(rows.begin(), rows.end());
  return rows;
}

// ============================================================================================
// Active-set polish
// ============================================================================================

// x on the active set: variables joined by active rows move together, so each component is a
// weighted mean of (target - relative offset). Returns false if the active rows contradict.
bool solve_active_set(const DifferenceQP& qp, const std::vector<char>& active,
                      Eigen::VectorXd& x) {
  const int n = int(qp.targets.size());
  std::vector<std::vector<int>> adjacent(n);
  for (int k = 0; k < int(qp.rows.size()); ++k)
    if (active[k]) {
      adjacent[qp.rows[k].i].push_back(k);
      adjacent[qp.rows[k].j].push_back(k);
    }
  Eigen::VectorXd d = Eigen::VectorXd::Zero(n);
  std::vector<int> component(n, -1);
  std::vector<int> order;
  for (int root = 0; root < n; ++root) {
    if (component[root] >= 0) continue;
    const size_t first = order.size();
    component[root] = root;
    order.push_back(root);
    for (size_t q = first; q < order.size(); ++q) {
      const int u = order[q];
      for (int k : adjacent[u]) {
        const DifferenceRow& r = qp.rows[k];
        const int v = r.i == u ? r.j : r.i;
        const double dv = r.i == u ? d[u] - r.lower : d[u] + r.lower;  // d_i - d_j = lower
        if (component[v] < 0) {
          component[v] = root;
          d[v] = dv;
          order.push_back(v);
        } else if (std::abs(d[v] - dv) > kActive) {
          return false;
        }
      }
    }
    double num = 0.0, den = 0.0;
    for (size_t q = first; q < order.size(); ++q) {
      const int v = order[q];
      num += qp.weights[v] * (qp.targets[v] - d[v]);
      den += qp.weights[v];
    }
    for (size_t q = first; q < order.size(); ++q) x[order[q]] = num / den + d[order[q]];
  }
  return true;
}

// Exact optimum from an approximate one: the rows the IPM holds tight with a nonzero multiplier
// become equalities, plus any row the exact solve then violates (until none). Returns false
// (x untouched) when that set contradicts itself.
bool polish(const DifferenceQP& qp, const Eigen::VectorXd& multipliers, Eigen::VectorXd& x) {
  const int m = int(qp.rows.size());
  const double tiny = 1e-8 * (1.0 + multipliers.cwiseAbs().maxCoeff());
  std::vector<char> active(m);
  for (int k = 0; k < m; ++k)
    active[k] = qp.rows[k].equal ||
                (slack(qp.rows[k], x) <= kActive && std::abs(multipliers[k]) > tiny);
  Eigen::VectorXd y = x;
  for (int iteration = 0; iteration <= m; ++iteration) {
    if (!solve_active_set(qp, active, y)) return false;
    bool added = false;
    for (int k = 0; k < m; ++k)
      if (!active[k] && slack(qp.rows[k], y) < -kFeasible) active[k] = added = true;
    if (!added) {
      x = y;
      return true;
    }
  }
  return false;
}

// ============================================================================================
// ALGLIB sparse IPM
// ============================================================================================

// x and the multipliers of the rows.
std::pair<Eigen::VectorXd, Eigen::VectorXd> interior_point(const DifferenceQP& qp) {
  const int n = int(qp.targets.size());
  const int m = int(qp.rows.size());
  // Only the argmin matters: normalise the weights so the IPM's tolerances see O(1) terms.
  const double w_scale = qp.weights.mean();
  try {
    alglib::minqpstate state;
    alglib::minqpcreate(n, state);
    alglib::sparsematrix h;
    alglib::sparsecreate(n, n, n, h);
    alglib::real_1d_array b, x0, scale;
    b.setlength(n);
    x0.setlength(n);
    scale.setlength(n);
    for (int k = 0; k < n; ++k) {
      const double w = qp.weights[k] / w_scale;
      alglib::sparseset(h, k, k, 2.0 * w);
      b[k] = -2.0 * w * qp.targets[k];
      x0[k] = qp.targets[k];
      scale[k] = 1.0;
    }
    alglib::sparseconverttocrs(h);
    alglib::minqpsetquadratictermsparse(state, h, true);
    alglib::minqpsetlinearterm(state, b);
    alglib::minqpsetstartingpoint(state, x0);
    alglib::minqpsetscale(state, scale);

    alglib::sparsematrix a;
    alglib::sparsecreate(m, n, 2 * m, a);
    alglib::real_1d_array al, au;
    al.setlength(m);
    au.setlength(m);
    for (int k = 0; k < m; ++k) {
      const DifferenceRow& r = qp.rows[k];
      alglib::sparseset(a, k, r.i, 1.0);
      alglib::sparseset(a, k, r.j, -1.0);
      al[k] = r.lower;
      au[k] = r.equal ? r.lower : alglib::fp_posinf;
    }
    alglib::sparseconverttocrs(a);
    alglib::minqpsetlc2(state, a, al, au, m);
    alglib::minqpsetalgosparseipm(state, 1e-10);
    alglib::minqpoptimize(state);
    alglib::real_1d_array x;
    alglib::minqpreport report;
    alglib::minqpresults(state, x, report);
    POLYCUBE_REQUIRE(report.terminationtype > 0, "ALGLIB minqp failed, termination type " +
                                                     std::to_string(report.terminationtype));
    Eigen::VectorXd result(n), lambda(m);
    for (int k = 0; k < n; ++k) result[k] = x[k];
    for (int k = 0; k < m; ++k) lambda[k] = report.laglc[k];
    return {result, lambda};
  } catch (const alglib::ap_error& e) {
    POLYCUBE_FAIL("ALGLIB: " + e.msg);
  }
}


// Longest paths from a virtual source joined to every vertex with weight 0 (Bellman-Ford), in
// dist (#n, zeros); a vertex still improving in pass n lies on or behind a positive cycle: it
// is returned (-1 when there is none), its chain in pred_edge.
int longest_paths(const std::vector<Edge>& edges, std::vector<double>& dist, std::vector<int>& pred_edge) {
  const int n = int(dist.size());
  for (int pass = 0; pass < n; ++pass) {
    int last = -1;
    for (int e = 0; e < int(edges.size()); ++e) {
      const Edge& edge = edges[e];
      // The margin keeps round-off in chains of equalities from looking like a cycle.
      if (dist[edge.from] + edge.weight <= dist[edge.to] + kFeasible) continue;
      dist[edge.to] = dist[edge.from] + edge.weight;
      pred_edge[edge.to] = e;
      last = edge.to;
    }
    if (last < 0) return -1;
    if (pass == n - 1) return last;
  }
  return -1;
}

}  // namespace

std::vector<int> positive_cycle(int n, const std::vector<DifferenceRow>& rows) {
  const std::vector<Edge> edges = constraint_edges(rows);
  std::vector<double> dist(n, 0.0);
  std::vector<int> pred_edge(n, -1);
  const int last = longest_paths(edges, dist, pred_edge);
  return last < 0 ? std::vector<int>{} : cycle_rows(last, pred_edge, edges);
}

DifferencePotential::DifferencePotential(int n, const std::vector<DifferenceRow>& rows)
    : out_(n), dist_(n, 0.0), pred_(n, {-1, -1}), rows_(int(rows.size())), queued_(n, 0) {
  const std::vector<Edge> edges = constraint_edges(rows);
  std::vector<int> pred_edge(n, -1);
  feasible_ = longest_paths(edges, dist_, pred_edge) < 0;
  for (const Edge& e : edges) out_[e.from].push_back({e.to, e.weight, e.row});
}

bool DifferencePotential::add(const std::vector<DifferenceRow>& rows, std::vector<int>* cycle) {
  if (!feasible_) return false;
  changed_.clear();
  pushed_.clear();
  for (const DifferenceRow& r : rows) {
    const int row = rows_++;
    if (!add_edge(r.j, r.i, r.lower, row, cycle) || (r.equal && !add_edge(r.i, r.j, -r.lower, row, cycle))) {
      undo();
      return false;
    }
  }
  return true;
}

void DifferencePotential::undo() {
  for (auto it = changed_.rbegin(); it != changed_.rend(); ++it) dist_[it->first] = it->second;
  for (int from : pushed_) {
    rows_ = std::min(rows_, out_[from].back().row);
    out_[from].pop_back();
  }
  changed_.clear();
  pushed_.clear();
}

// The rows before were free of positive cycles, so a new one must pass through this edge: it
// is there iff lifting `to` and what follows it lifts `from`.
bool DifferencePotential::add_edge(int from, int to, double weight, int row, std::vector<int>* cycle) {
  out_[from].push_back({to, weight, row});
  pushed_.push_back(from);
  if (dist_[from] + weight <= dist_[to] + kFeasible) return true;
  auto lift = [&](int v, double d, int u, int r) {
    changed_.emplace_back(v, dist_[v]);
    dist_[v] = d;
    pred_[v] = {u, r};
    if (!queued_[v]) queued_[v] = 1, queue_.push_back(v);
  };
  lift(to, dist_[from] + weight, from, row);
  int closing = -1, last = -1;  // the edge last -> from that would lift `from`
  for (size_t q = 0; q < queue_.size() && closing < 0; ++q) {
    const int u = queue_[q];
    queued_[u] = 0;
    for (const Out& e : out_[u]) {
      if (dist_[u] + e.weight <= dist_[e.to] + kFeasible) continue;
      if (e.to == from) {
        closing = e.row, last = u;
        break;
      }
      lift(e.to, dist_[u] + e.weight, u, e.row);
    }
  }
  for (int v : queue_) queued_[v] = 0;
  queue_.clear();
  if (closing < 0) return true;
  if (cycle) {  // back from `last` along the lifts to `to`, then the new edge
    cycle->assign(1, closing);
    for (int v = last, steps = 0; v != from && steps <= int(dist_.size()); v = pred_[v].first, ++steps)
      cycle->push_back(pred_[v].second);
  }
  return false;
}

double max_violation(const std::vector<DifferenceRow>& rows, const Eigen::VectorXd& x) {
  double worst = 0.0;
  for (const DifferenceRow& r : rows) {
    const double s = slack(r, x);
    worst = std::max(worst, r.equal ? std::abs(s) : -s);
  }
  return worst;
}

DifferenceSolve solve_difference_qp(const DifferenceQP& qp) {
  DifferenceSolve result;
  if (max_violation(qp.rows, qp.targets) <= kFeasible) {
    result.x = qp.targets;
    result.unconstrained = result.polished = true;
    return result;
  }
  Eigen::VectorXd multipliers;
  std::tie(result.x, multipliers) = interior_point(qp);
  result.polished = polish(qp, multipliers, result.x);
  return result;
}

}  // namespace polycube::detail
