// Graph-cut labeling of triangles with +-X/Y/Z: alpha-expansion (Boykov, Veksler, Zabih 2001)
// of data + Potts-like smoothness, each expansion a max-flow by boykov_kolmogorov_max_flow.
#include "proposal/proposal_internal.h"

#include <boost/graph/adjacency_list.hpp>
#include <boost/graph/boykov_kolmogorov_max_flow.hpp>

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

class CutGraph {
 public:
  explicit CutGraph(int n) : g_(n + 2), s_(n), t_(n + 1), source_(n, 0.0), sink_(n, 0.0) {}
  // Cost paid when node i ends on the sink side (ts) / on the source side (tt).
  void add_unary(int i, double if_sink_side, double if_source_side) {
    source_[i] += if_sink_side;
    sink_[i] += if_source_side;
  }
  // Cost paid when i is on the source side and j on the sink side, and vice versa.
  void add_pair(int i, int j, double ij, double ji) { link(i, j, ij, ji); }
  // Solves; afterwards on_source_side(i) tells the side of node i.
  void solve() {
    for (int i = 0; i < s_; ++i) {
      // Only the difference matters; one t-link per node keeps the graph small.
      const double d = source_[i] - sink_[i];
      if (d > 0) link(s_, i, d, 0.0);
      if (d < 0) link(i, t_, -d, 0.0);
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
  void link(int i, int j, double ij, double ji) {
    const auto e = boost::add_edge(i, j, g_).first;
    const auto r = boost::add_edge(j, i, g_).first;
    g_[e].capacity = ij;
    g_[r].capacity = ji;
    g_[e].reverse = r;
    g_[r].reverse = e;
  }
  Graph g_;
  int s_, t_;
  std::vector<double> source_, sink_;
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

// One expansion move: every face may switch to alpha. Faces already labeled alpha stay (they
// are not in the graph); x = sink side = keep the current label.
bool expand(const Context& ctx, const std::vector<double>& w, int alpha, std::vector<int>& l) {
  const int nf = ctx.num_faces();
  std::vector<int> node(nf, -1);
  int n = 0;
  for (int f = 0; f < nf; ++f)
    if (l[f] != alpha) node[f] = n++;
  if (n == 0) return false;
  CutGraph g(n);
  for (int f = 0; f < nf; ++f) {
    if (node[f] < 0) continue;
    g.add_unary(node[f], ctx.data(f, l[f]), ctx.data(f, alpha));
    for (int h = 3 * f; h < 3 * f + 3; ++h) {
      const int q = ctx.topo.twin[h] / 3;
      if (w[h] == 0) continue;
      if (node[q] < 0) {  // neighbour fixed at alpha: pay when f keeps its label
        g.add_unary(node[f], w[h] * label_distance(l[f], alpha), 0.0);
        continue;
      }
      if (q < f) continue;  // each pair once
      // E(x_f, x_q) with A = E(alpha, alpha) = 0, B = E(alpha, keep), C = E(keep, alpha),
      // D = E(keep, keep); submodular since the distance is a metric.
      const double B = w[h] * label_distance(alpha, l[q]);
      const double C = w[h] * label_distance(l[f], alpha);
      const double D = w[h] * label_distance(l[f], l[q]);
      g.add_unary(node[f], C, 0.0);
      g.add_unary(node[q], D - C, 0.0);
      g.add_pair(node[f], node[q], B + C - D, 0.0);
    }
  }
  g.solve();
  bool changed = false;
  for (int f = 0; f < nf; ++f)
    if (node[f] >= 0 && g.on_source_side(node[f])) l[f] = alpha, changed = true;
  return changed;
}

}  // namespace

std::vector<int> graph_cut_labels(const Context& ctx, const LabelingParams& params) {
  const int nf = ctx.num_faces();
  std::vector<int> l(nf);
  for (int f = 0; f < nf; ++f) ctx.data.row(f).minCoeff(&l[f]);
  const std::vector<double> w = edge_weights(ctx, params);
  double e = energy(ctx, w, l);
  for (int cycle = 0; cycle < params.max_cycles; ++cycle) {
    bool improved = false;
    for (int alpha = 0; alpha < 6; ++alpha) {
      std::vector<int> trial = l;
      if (!expand(ctx, w, alpha, trial)) continue;
      const double te = energy(ctx, w, trial);
      // Flow is computed in floating point; accept strict decreases only, so cycles end.
      if (te < e - 1e-12 * std::abs(e)) l.swap(trial), e = te, improved = true;
    }
    if (!improved) break;
  }
  return l;
}

}  // namespace polycube::proposal
