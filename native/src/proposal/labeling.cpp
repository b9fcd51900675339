// Graph-cut labeling of triangles with +-X/Y/Z: alpha-expansion (Boykov, Veksler, Zabih 2001)
// of data + Potts-like smoothness, each expansion a max-flow by boykov_kolmogorov_max_flow.
#include "proposal/proposal_internal.h"

#include <boost/graph/adjacency_list.hpp>
#include <boost/graph/boykov_kolmogorov_max_flow.hpp>

#include <algorithm>
#include <cmath>

// GCC reports a false maybe-uninitialized inside Boost's edge iterators (boost/graph/detail).
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"

namespace polycube::proposal {

namespace {

// ---------------------------------------------------------------------------------------------
// s-t graph on top of Boost
// ---------------------------------------------------------------------------------------------

using Traits = boost::adjacency_list_traits<boost::vecS, boost::vecS, boost::directedS>;
struct VertexProps {
  Traits::edge_descriptor pred;
  boost::default_color_type color = boost::white_color;
  long distance = 0;
};
struct EdgeProps {
  double capacity = 0, residual = 0;
  Traits::edge_descriptor reverse;
};
using Graph = boost::adjacency_list<boost::vecS, boost::vecS, boost::directedS, VertexProps,
                                    EdgeProps>;

// The faces' s-t graph, built once: a node per face, both directed edges per mesh edge and a
// t-link each way per node. Each expansion only sets capacities, so the graph's many small
// allocations (half of an expansion's time at 300K triangles) are paid once per labeling.
class CutGraph {
 public:
  explicit CutGraph(const Context& ctx)
      : g_(ctx.num_faces() + 2), s_(ctx.num_faces()), t_(ctx.num_faces() + 1),
        pair_(3 * ctx.num_faces()), source_(ctx.num_faces()), sink_(ctx.num_faces()),
        unary_source_(ctx.num_faces(), 0.0), unary_sink_(ctx.num_faces(), 0.0) {
    for (int h = 0; h < 3 * ctx.num_faces(); ++h)
      if (h < ctx.topo.twin[h]) pair_[h] = link(h / 3, ctx.topo.twin[h] / 3);
    for (int i = 0; i < s_; ++i) source_[i] = link(s_, i), sink_[i] = link(i, t_);
  }
  // Every capacity back to 0, the flow undone.
  void clear() {
    for (auto [e, end] = boost::edges(g_); e != end; ++e) g_[*e].capacity = g_[*e].residual = 0;
    std::fill(unary_source_.begin(), unary_source_.end(), 0.0);
    std::fill(unary_sink_.begin(), unary_sink_.end(), 0.0);
  }
  // Cost paid when node i ends on the sink side (ts) / on the source side (tt).
  void add_unary(int i, double if_sink_side, double if_source_side) {
    unary_source_[i] += if_sink_side;
    unary_sink_[i] += if_source_side;
  }
  // Across half-edge h (h < twin): cost paid when face h/3 is on the source side and its
  // neighbour on the sink side.
  void add_pair(int h, double cost) { g_[pair_[h]].capacity += cost; }
  // Solves; afterwards on_source_side(i) tells the side of node i.
  void solve() {
    for (int i = 0; i < s_; ++i) {
      // Only the difference matters; one t-link per node keeps the flow small.
      const double d = unary_source_[i] - unary_sink_[i];
      if (d > 0) g_[source_[i]].capacity = d;
      if (d < 0) g_[sink_[i]].capacity = -d;
    }
    boost::boykov_kolmogorov_max_flow(g_, get(&EdgeProps::capacity, g_),
                                      get(&EdgeProps::residual, g_),
                                      get(&EdgeProps::reverse, g_), get(&VertexProps::pred, g_),
                                      get(&VertexProps::color, g_),
                                      get(&VertexProps::distance, g_),
                                      get(boost::vertex_index, g_), s_, t_);
  }
  bool on_source_side(int i) const { return g_[i].color == boost::black_color; }

 private:
  Traits::edge_descriptor link(int i, int j) {
    const auto e = boost::add_edge(i, j, g_).first;
    const auto r = boost::add_edge(j, i, g_).first;
    g_[e].reverse = r;
    g_[r].reverse = e;
    return e;
  }
  Graph g_;
  int s_, t_;
  std::vector<Traits::edge_descriptor> pair_;  // #3F: the edge face -> neighbour, for h < twin
  std::vector<Traits::edge_descriptor> source_, sink_;  // #F t-links
  std::vector<double> unary_source_, unary_sink_;
};

// ---------------------------------------------------------------------------------------------
// Energy
// ---------------------------------------------------------------------------------------------

// Label distance of the smoothness term: 0 equal, 1 different axes, 2 opposite. A metric, so
// expansion moves stay exact, and folds (opposite charts meeting) cost twice as much.
double label_distance(int a, int b) { return a == b ? 0.0 : a / 2 == b / 2 ? 2.0 : 1.0; }

// Edge weight per half-edge: cheap along creases, proportional to length.
std::vector<double> edge_weights(const Context& ctx, const LabelingParams& p) {
  std::vector<double> w(3 * ctx.num_faces(), 0.0);
  const RowMatrixX3d& V = *ctx.V;
  for (int h = 0; h < int(w.size()); ++h) {
    if (ctx.locked[h]) continue;  // a locked seam is a boundary anyway
    const int f = h / 3, g = ctx.topo.twin[h] / 3;
    const double len = (V.row(ctx.topo.to(h)) - V.row(ctx.topo.from(h))).norm() / ctx.edge_scale;
    const double crease = 1.0 - ctx.normals.row(f).dot(ctx.normals.row(g));
    w[h] = p.smoothness * len * std::exp(-crease / p.crease_width);
  }
  return w;
}

double energy(const Context& ctx, const std::vector<double>& w, const std::vector<int>& l) {
  double e = 0;
  for (int f = 0; f < ctx.num_faces(); ++f) e += ctx.data(f, l[f]);
  for (int h = 0; h < int(w.size()); ++h)
    if (h < ctx.topo.twin[h]) e += w[h] * label_distance(l[h / 3], l[ctx.topo.twin[h] / 3]);
  return e;
}

// One expansion move: every face may switch to alpha; faces already labeled alpha are held on
// the source side. Source side = alpha, sink side = keep the current label.
// hold: more than any cut costs, what a face labeled alpha pays on the sink side.
bool expand(const Context& ctx, const std::vector<double>& w, double hold, int alpha, CutGraph& g,
            std::vector<int>& l) {
  const int nf = ctx.num_faces();
  if (std::count(l.begin(), l.end(), alpha) == nf) return false;
  g.clear();
  for (int f = 0; f < nf; ++f) {
    if (l[f] == alpha) {
      g.add_unary(f, hold, 0.0);
      continue;
    }
    g.add_unary(f, ctx.data(f, l[f]), ctx.data(f, alpha));
    for (int h = 3 * f; h < 3 * f + 3; ++h) {
      const int q = ctx.topo.twin[h] / 3;
      if (w[h] == 0) continue;
      if (l[q] == alpha) {  // neighbour held at alpha: pay when f keeps its label
        g.add_unary(f, w[h] * label_distance(l[f], alpha), 0.0);
        continue;
      }
      // E(x_f, x_q) with A = E(alpha, alpha) = 0, B = E(alpha, keep), C = E(keep, alpha),
      // D = E(keep, keep); submodular since the distance is a metric.
      if (q < f) continue;  // each pair once
      const double B = w[h] * label_distance(alpha, l[q]);
      const double C = w[h] * label_distance(l[f], alpha);
      const double D = w[h] * label_distance(l[f], l[q]);
      g.add_unary(f, C, 0.0);
      g.add_unary(q, D - C, 0.0);
      g.add_pair(h, B + C - D);
    }
  }
  g.solve();
  bool changed = false;
  for (int f = 0; f < nf; ++f)
    if (l[f] != alpha && g.on_source_side(f)) l[f] = alpha, changed = true;
  return changed;
}

}  // namespace

std::vector<int> graph_cut_labels(const Context& ctx, const LabelingParams& params) {
  const int nf = ctx.num_faces();
  std::vector<int> l(nf);
  for (int f = 0; f < nf; ++f) ctx.data.row(f).minCoeff(&l[f]);
  const std::vector<double> w = edge_weights(ctx, params);
  CutGraph graph(ctx);
  double hold = 1;  // above the whole energy's bound: every data term and twice every edge
  for (double x : w) hold += 2 * x;
  for (int f = 0; f < nf; ++f) hold += ctx.data.row(f).maxCoeff();
  double e = energy(ctx, w, l);
  for (int cycle = 0; cycle < params.max_cycles; ++cycle) {
    bool improved = false;
    for (int alpha = 0; alpha < 6; ++alpha) {
      if (params.cancel && params.cancel->load(std::memory_order_relaxed)) return l;
      std::vector<int> trial = l;
      if (!expand(ctx, w, hold, alpha, graph, trial)) continue;
      const double te = energy(ctx, w, trial);
      // Flow is computed in floating point; accept strict decreases only, so cycles end.
      if (te < e - 1e-12 * std::abs(e)) l.swap(trial), e = te, improved = true;
    }
    if (!improved) break;
  }
  return l;
}

}  // namespace polycube::proposal
