// Topology repair of a labeling, one local relabeling per problem and the whole labeling
// re-validated after every round, until the charts form a valid polycube graph:
//   small_chart        a chart below the minimum area joins its best neighbour
//   opposite_charts    two charts of one axis touch: a band of a third axis goes between them
//   corner_split       four or more boundary edges at a vertex: one wedge of its fan joins a
//                      neighbouring wedge, leaving corners of three charts
//   handle_cut         a chart with a handle: its faces whose normal fits another label take it
//                      if that lowers its genus (and leaves no small chart), else a strip
//                      across the handle gets another label
//   corner_free_loop   a boundary loop without corners: the smaller chart joins the other
//   dangling_seam      a locked seam ends inside a chart: extended to the chart's boundary by
//                      shortest paths, it cuts the chart, and the smaller side takes another
//                      axis's label
//   degenerate_arc     an arc whose ends share their third chart (a loop of two corners), a
//                      self-loop arc or a coloring conflict: the chart involved whose merge
//                      costs least data merges (if that does not converge, a second run merges
//                      the smallest)
// Once the layout is valid (with RepairParams::max_embed_rounds > 0), solve() checks that it
// embeds, and the embedding feedback (embedding_feedback.cpp) answers its errors.
// Faces of a handle cut strip are never merged away nor taken by corner_split, so later rules
// cannot close the handle again.
#include "proposal/repairer.h"

#include "polycube/coloring.h"
#include "polycube/shape_space.h"
#include "polycube/solve.h"

#include <algorithm>
#include <limits>
#include <map>
#include <numeric>
#include <set>

namespace polycube::proposal {

namespace {

// A relabeling that leaves charts of one axis touching costs this much per neighbour, in the
// units of the data term (whose total is at most 1).
constexpr double kConflictCost = 1.0;
constexpr int kHandleCutTries = 24;
constexpr int kLoopBandRings = 3;  // width of the band that puts corners on a loop

// Genus of an edge-connected set of faces: 2 - 2g = chi + boundary loops, with a vertex where
// the set pinches counted once per fan (chi = interior vertices - interior edges + faces).
// Costs O(n log n) in the set's size n, whatever the mesh's.
int face_set_genus(const Context& ctx, const std::vector<int>& faces) {
  std::vector<int> in = faces;
  std::sort(in.begin(), in.end());
  const auto outside = [&](int h) {
    return ctx.topo.twin[h] < 0 || !std::binary_search(in.begin(), in.end(), ctx.topo.twin[h] / 3);
  };
  std::set<int> on_boundary;
  int interior_edges = 0;
  for (int f : faces)
    for (int h = 3 * f; h < 3 * f + 3; ++h)
      if (outside(h)) on_boundary.insert(ctx.topo.from(h));
      else interior_edges += h < ctx.topo.twin[h];
  std::set<int> interior_vertices;
  for (int f : faces)
    for (int k = 0; k < 3; ++k)
      if (!on_boundary.count((*ctx.F)(f, k))) interior_vertices.insert((*ctx.F)(f, k));
  std::set<int> visited;
  const int loops = boundary_loops(ctx, faces, outside, [&](int h) { return visited.insert(h).second; });
  const int chi = int(interior_vertices.size()) - interior_edges + int(faces.size());
  return (2 - chi - loops) / 2;
}

}  // namespace

void Repairer::find_charts_now() {
  charts = find_charts(ctx, labels);
  chart_has_cut.assign(charts.count(), 0);
  for (int f = 0; f < ctx.num_faces(); ++f)
    if (cut_face[f]) chart_has_cut[charts.face_chart[f]] = 1;
}

std::set<int> Repairer::neighbour_charts(const std::vector<int>& faces, int own) const {
  std::set<int> out;
  for (int f : faces)
    for (int h = 3 * f; h < 3 * f + 3; ++h) {
      const int c = charts.face_chart[ctx.topo.twin[h] / 3];
      if (c != own && separates(ctx, labels, h)) out.insert(c);
    }
  return out;
}

double Repairer::relabel_cost(const std::vector<int>& faces, const std::set<int>& nbrs, int l) const {
  double cost = data_cost(ctx, faces, l);
  for (int c : nbrs)
    if (charts.label[c] / 2 == l / 2 && charts.label[c] != l) cost += kConflictCost;
  return cost;
}

int Repairer::best_label(const std::vector<int>& faces, const std::set<int>& nbrs,
               const std::vector<int>& candidates) const {
  int best = -1;
  double best_cost = std::numeric_limits<double>::infinity();
  for (int l : candidates) {
    const double c = relabel_cost(faces, nbrs, l);
    if (c < best_cost) best_cost = c, best = l;
  }
  return best;
}

void Repairer::relabel(const std::vector<int>& faces, int l) {
  for (int f : faces) labels[f] = l;
}

bool Repairer::merge_chart(int c, bool allow_conflict) {
  if (chart_has_cut[c]) return false;
  const std::set<int> nbrs = neighbour_charts(charts.faces[c], c);
  std::vector<int> candidates;
  for (int n : nbrs)
    if (charts.label[n] != charts.label[c]) candidates.push_back(charts.label[n]);
  if (candidates.empty()) return false;
  const int l = best_label(charts.faces[c], nbrs, candidates);
  if (!allow_conflict && relabel_cost(charts.faces[c], nbrs, l) >= kConflictCost) return false;
  relabel(charts.faces[c], l);
  return true;
}

bool Repairer::fix_small_charts() {
  std::vector<int> order;
  for (int c = 0; c < charts.count(); ++c)
    if (charts.area[c] < params.min_chart_area) order.push_back(c);
  std::sort(order.begin(), order.end(),
            [&](int a, int b) { return charts.area[a] < charts.area[b]; });
  std::vector<char> touched(charts.count(), 0);
  bool changed = false;
  for (int c : order) {
    const std::set<int> nbrs = neighbour_charts(charts.faces[c], c);
    if (touched[c] || std::any_of(nbrs.begin(), nbrs.end(), [&](int n) { return touched[n]; }))
      continue;
    if (!merge_chart(c, false)) continue;
    touched[c] = 1;
    for (int n : nbrs) touched[n] = 1;
    fire("small_chart");
    changed = true;
  }
  return changed;
}

bool Repairer::fix_opposite_charts() {
  std::set<std::pair<int, int>> pairs;
  for (int h = 0; h < 3 * ctx.num_faces(); ++h) {
    const int a = charts.face_chart[h / 3], b = charts.face_chart[ctx.topo.twin[h] / 3];
    if (a < b && charts.label[a] / 2 == charts.label[b] / 2) pairs.emplace(a, b);
  }
  std::vector<char> touched(charts.count(), 0);
  bool changed = false;
  for (auto [a, b] : pairs) {
    if (touched[a] || touched[b]) continue;
    const int small = charts.area[a] <= charts.area[b] ? a : b, other = a + b - small;
    // A band of the smaller chart along the shared boundary, one vertex ring wide, so that
    // the two charts do not even share a vertex afterwards.
    std::vector<char> on_boundary(ctx.topo.num_vertices, 0);
    for (int f : charts.faces[small])
      for (int h = 3 * f; h < 3 * f + 3; ++h)
        if (charts.face_chart[ctx.topo.twin[h] / 3] == other)
          on_boundary[ctx.topo.from(h)] = on_boundary[ctx.topo.to(h)] = 1;
    std::vector<int> band;
    for (int f : charts.faces[small])
      if (on_boundary[(*ctx.F)(f, 0)] || on_boundary[(*ctx.F)(f, 1)] || on_boundary[(*ctx.F)(f, 2)])
        band.push_back(f);
    std::vector<int> candidates;
    for (int l = 0; l < 6; ++l)
      if (l / 2 != charts.label[small] / 2) candidates.push_back(l);
    // A band over half the chart is the chart: relabel it whole.
    if (2 * band.size() >= charts.faces[small].size()) band = charts.faces[small];
    const std::set<int> nbrs = neighbour_charts(band, small);
    relabel(band, best_label(band, nbrs, candidates));
    touched[a] = touched[b] = 1;
    fire("opposite_charts");
    changed = true;
  }
  return changed;
}

int Repairer::local_problems(const std::vector<int>& faces) const {
  std::set<int> verts;
  int p = 0;
  for (int f : faces)
    for (int i = 0; i < 3; ++i) {
      verts.insert((*ctx.F)(f, i));
      const int h = 3 * f + i, g = ctx.topo.twin[h] / 3;
      p += labels[f] != labels[g] && labels[f] / 2 == labels[g] / 2;
    }
  for (int v : verts) p += std::max(0, boundary_valence(ctx, labels, v) - 3);
  return p;
}

std::vector<std::vector<int>> Repairer::wedges(int v) const {
  std::vector<int> hs;  // outgoing half-edges of v, counter-clockwise
  const int h0 = ctx.topo.out_he[ctx.topo.out_start[v]];
  for (int h = h0;;) {
    hs.push_back(h);
    h = ctx.topo.rotate_ccw(h);
    if (h == h0) break;
  }
  // Start right after a boundary edge so that no wedge wraps around the list's end.
  const int k = int(hs.size());
  int start = 0;
  while (start < k && !separates(ctx, labels, hs[start])) ++start;
  std::vector<std::vector<int>> out;
  for (int i = 0; i < k; ++i) {
    const int h = hs[(start + i) % k];
    if (i == 0 || separates(ctx, labels, h)) out.emplace_back();
    out.back().push_back(h / 3);
  }
  return out;
}

void Repairer::split_corner(int v) {
  const std::vector<std::vector<int>> ws = wedges(v);
  std::set<int> fan_labels;
  for (const auto& w : ws) fan_labels.insert(labels[w[0]]);
  std::vector<int> best_faces;
  int best_label = -1, best_problems = std::numeric_limits<int>::max();
  double best_cost = 0;
  for (const auto& w : ws) {
    if (std::any_of(w.begin(), w.end(), [&](int f) { return cut_face[f]; })) continue;
    const int own = labels[w[0]];
    std::vector<int> area_faces = w;  // evaluate problems on the wedge and its edge neighbours
    for (int f : w)
      for (int h = 3 * f; h < 3 * f + 3; ++h) area_faces.push_back(ctx.topo.twin[h] / 3);
    for (int l : fan_labels) {
      if (l == own) continue;
      relabel(w, l);
      const int problems = local_problems(area_faces);
      const double cost = data_cost(ctx, w, l) - data_cost(ctx, w, own);
      relabel(w, own);
      if (problems < best_problems || (problems == best_problems && cost < best_cost))
        best_problems = problems, best_cost = cost, best_faces = w, best_label = l;
    }
  }
  if (best_label >= 0) relabel(best_faces, best_label);
}

bool Repairer::fix_corners() {
  bool changed = false;
  for (int v = 0; v < ctx.topo.num_vertices; ++v) {
    if (boundary_valence(ctx, labels, v) < 4) continue;
    split_corner(v);
    fire("corner_split");
    changed = true;
  }
  return changed;
}

bool Repairer::cut_handle(int c) {
  const std::vector<int>& faces = charts.faces[c];
  const int nv = ctx.topo.num_vertices;
  std::vector<int> boundary_faces;
  std::vector<char> boundary_vertex(nv, 0);
  for (int f : faces)
    for (int h = 3 * f; h < 3 * f + 3; ++h)
      if (separates(ctx, labels, h)) {
        boundary_vertex[ctx.topo.from(h)] = boundary_vertex[ctx.topo.to(h)] = 1;
        if (boundary_faces.empty() || boundary_faces.back() != f) boundary_faces.push_back(f);
      }
  if (boundary_faces.empty()) return false;
  if (split_misfits(c)) return true;
  const std::vector<int> parent = face_tree(c, {boundary_faces[0]});
  const std::vector<int> nearest = face_tree(c, boundary_faces);
  std::vector<int> root(nv);
  std::iota(root.begin(), root.end(), 0);
  auto find = [&](int v) {
    while (root[v] != v) v = root[v] = root[root[v]];
    return boundary_vertex[v] ? -1 : v;  // all boundary vertices are one
  };
  std::vector<int> candidates;
  for (int l = 0; l < 6; ++l)
    if (l / 2 != charts.label[c] / 2) candidates.push_back(l);
  // A strip whose two ends reach the same chart X has side arcs from X back to X, along X's
  // axis (neither c's nor the strip's): of length 0 whatever the offsets. The first strip
  // whose ends reach different charts is cut, else the first of all.
  std::vector<int> fallback;
  int tries = 0;
  [&] {
    for (int f : faces)
      for (int h = 3 * f; h < 3 * f + 3; ++h) {
        const int g = ctx.topo.twin[h] / 3;
        if (f > g || separates(ctx, labels, h) || parent[g] == f || parent[f] == g) continue;
        const int a = find(ctx.topo.from(h)), b = find(ctx.topo.to(h));
        if (a != b) {
          if (a < 0) boundary_vertex[b] = 1;  // joined to the boundary
          else if (b < 0) boundary_vertex[a] = 1;
          else root[a] = b;
          continue;
        }
        if (++tries > kHandleCutTries) return;
        std::vector<int> strip;
        std::set<int> ends[2];  // the charts each end reaches
        for (int i = 0; i < 2; ++i) {
          int x = i ? g : f;
          for (; nearest[x] >= 0; x = nearest[x]) strip.push_back(x);
          strip.push_back(x);
          ends[i] = neighbour_charts({x}, c);
        }
        std::sort(strip.begin(), strip.end());
        strip.erase(std::unique(strip.begin(), strip.end()), strip.end());
        if (!absorb_pockets(c, strip)) continue;
        const bool same_end = std::any_of(ends[0].begin(), ends[0].end(), [&](int e) { return ends[1].count(e) > 0; });
        if (!same_end) return fallback.swap(strip);
        if (fallback.empty()) fallback.swap(strip);
      }
  }();
  if (fallback.empty()) return false;
  relabel(fallback, best_label(fallback, neighbour_charts(fallback, c), candidates));
  for (int x : fallback) cut_face[x] = 1;
  return true;
}

bool Repairer::split_misfits(int c) {
  std::vector<int> strip;
  for (int f : charts.faces[c])
    if (best_data_label(f, -1) != charts.label[c]) strip.push_back(f);
  if (strip.empty() || !absorb_pockets(c, strip) || !lowers_genus(c, strip)) return false;
  Labels trial = labels;
  for (int f : strip) trial[f] = best_data_label(f, charts.label[c]);
  const Charts split = find_charts(ctx, trial);
  for (int f : strip)
    if (split.area[split.face_chart[f]] < params.min_chart_area) return false;
  labels.swap(trial);
  for (int f : strip) cut_face[f] = 1;
  return true;
}

int Repairer::best_data_label(int f, int except) const {
  int best = -1;
  for (int l = 0; l < 6; ++l)
    if (l != except && (best < 0 || ctx.data(f, l) < ctx.data(f, best))) best = l;
  return best;
}

bool Repairer::lowers_genus(int c, const std::vector<int>& strip) const {
  std::vector<char> cut(ctx.num_faces(), 0);
  for (int f : strip) cut[f] = 1;
  std::vector<int> rest;
  for (int f : charts.faces[c])
    if (!cut[f]) rest.push_back(f);
  return face_set_genus(ctx, rest) < face_set_genus(ctx, charts.faces[c]);
}

std::vector<int> Repairer::face_tree(int c, const std::vector<int>& seeds) const {
  std::vector<int> parent(ctx.num_faces(), -1), queue = seeds;
  std::vector<char> reached(ctx.num_faces(), 0);
  for (int f : seeds) reached[f] = 1;
  for (size_t i = 0; i < queue.size(); ++i)
    for (int h = 3 * queue[i]; h < 3 * queue[i] + 3; ++h) {
      const int g = ctx.topo.twin[h] / 3;
      if (separates(ctx, labels, h) || reached[g] || charts.face_chart[g] != c) continue;
      reached[g] = 1, parent[g] = queue[i];
      queue.push_back(g);
    }
  return parent;
}

bool Repairer::absorb_pockets(int c, std::vector<int>& strip) const {
  std::vector<int> comp(ctx.num_faces(), -2);
  for (int f : charts.faces[c]) comp[f] = -1;
  for (int f : strip) comp[f] = -2;
  std::vector<std::vector<int>> comps;
  for (int f0 : charts.faces[c]) {
    if (comp[f0] != -1) continue;
    comps.emplace_back(1, f0);
    std::vector<int>& cf = comps.back();
    comp[f0] = int(comps.size()) - 1;
    for (size_t i = 0; i < cf.size(); ++i)
      for (int h = 3 * cf[i]; h < 3 * cf[i] + 3; ++h) {
        const int g = ctx.topo.twin[h] / 3;
        if (comp[g] != -1 || separates(ctx, labels, h)) continue;
        comp[g] = comp[f0];
        cf.push_back(g);
      }
  }
  if (comps.empty()) return false;
  std::sort(comps.begin(), comps.end(), [](const auto& x, const auto& y) { return x.size() > y.size(); });
  size_t pockets = 0;
  for (size_t i = 1; i < comps.size(); ++i) pockets += comps[i].size();
  if (pockets > strip.size()) return false;
  for (size_t i = 1; i < comps.size(); ++i) strip.insert(strip.end(), comps[i].begin(), comps[i].end());
  return true;
}

bool Repairer::split_corner_free_loop(const Error& e, int a, int b) {
  const int small = charts.area[a] <= charts.area[b] ? a : b;
  if (merge_chart(small, false)) return true;
  std::vector<char> near(ctx.topo.num_vertices, 0);
  for (const auto& [x, y] : e.edges) near[x] = near[y] = 1;
  for (int ring = 1; ring < kLoopBandRings; ++ring) {
    std::vector<char> grown = near;
    for (int c : {a, b})
      for (int f : charts.faces[c])
        if (near[(*ctx.F)(f, 0)] || near[(*ctx.F)(f, 1)] || near[(*ctx.F)(f, 2)])
          for (int k = 0; k < 3; ++k) grown[(*ctx.F)(f, k)] = 1;
    near.swap(grown);
  }
  double best_gain = 0;
  std::vector<std::pair<int, int>> best_moves;
  for (int c : {a, b}) {
    const int other = a + b - c;
    double gain = 0;
    std::vector<std::pair<int, int>> moves;
    for (int f : charts.faces[c]) {
      if (!near[(*ctx.F)(f, 0)] && !near[(*ctx.F)(f, 1)] && !near[(*ctx.F)(f, 2)]) continue;
      int best = charts.label[c];
      for (int l = 0; l < 6; ++l)
        if (l / 2 != charts.label[c] / 2 && l / 2 != charts.label[other] / 2 &&
            ctx.data(f, l) < ctx.data(f, best))
          best = l;
      if (best == charts.label[c]) continue;
      gain += ctx.data(f, charts.label[c]) - ctx.data(f, best);
      moves.emplace_back(f, best);
    }
    if (gain > best_gain) best_gain = gain, best_moves = moves;
  }
  if (best_moves.empty()) return merge_chart(small);
  for (auto [f, l] : best_moves) labels[f] = l;
  return true;
}

std::vector<int> Repairer::locked_chain(int v) const {
  std::vector<int> chain{v};
  for (int prev = -1, at = v;;) {
    int next = -1, seams = 0;
    for (int k = ctx.topo.out_start[at]; k < ctx.topo.out_start[at + 1]; ++k) {
      const int h = ctx.topo.out_he[k];
      if (!separates(ctx, labels, h)) continue;
      ++seams;
      if (ctx.locked[h] && ctx.topo.to(h) != prev) next = ctx.topo.to(h);
    }
    if ((at != v && seams != 2) || next < 0) return chain;
    prev = at, at = next;
    chain.push_back(at);
    if (at == v) return chain;  // a closed chain
  }
}

std::vector<int> Repairer::path_to_boundary(int v, int c, const std::vector<int>& chain) const {
  std::set<int> on_chain(chain.begin(), chain.end());
  std::map<int, std::pair<double, int>> best;  // vertex -> (distance, half-edge arriving)
  std::set<std::pair<double, int>> queue{{0.0, v}};
  best[v] = {0.0, -1};
  const RowMatrixX3d& V = *ctx.V;
  while (!queue.empty()) {
    const auto [d, u] = *queue.begin();
    queue.erase(queue.begin());
    if (u != v && boundary_valence(ctx, labels, u) > 0) {  // reached: walk back
      std::vector<int> path;
      for (int x = u; best[x].second >= 0; x = ctx.topo.from(best[x].second)) path.push_back(best[x].second);
      return path;
    }
    for (int k = ctx.topo.out_start[u]; k < ctx.topo.out_start[u + 1]; ++k) {
      const int h = ctx.topo.out_he[k], w = ctx.topo.to(h);
      if (on_chain.count(w) || separates(ctx, labels, h) || charts.face_chart[h / 3] != c) continue;
      const double dw = d + (V.row(w) - V.row(u)).norm();
      const auto it = best.find(w);
      if (it != best.end() && it->second.first <= dw) continue;
      if (it != best.end()) queue.erase({it->second.first, w});
      best[w] = {dw, h};
      queue.insert({dw, w});
    }
  }
  return {};
}

bool Repairer::fix_dangling_seam(int v) {
  const int c = charts.face_chart[vertex_fan(ctx, v)[0]];
  if (chart_has_cut[c]) return false;
  const std::vector<int> chain = locked_chain(v);
  std::set<std::pair<int, int>> cut;  // vertex pairs (low, high) the side stops at
  for (size_t k = 0; k + 1 < chain.size(); ++k)
    cut.insert(std::minmax(chain[k], chain[k + 1]));
  for (int end : {chain.front(), chain.back()}) {
    if (boundary_valence(ctx, labels, end) != 1) continue;
    const std::vector<int> path = path_to_boundary(end, c, chain);
    if (path.empty()) return false;
    for (int h : path) cut.insert(std::minmax(ctx.topo.from(h), ctx.topo.to(h)));
  }
  std::vector<int> side = smaller_side(c, cut);
  if (side.empty()) return false;
  std::vector<int> candidates;
  for (int l = 0; l < 6; ++l)
    if (l / 2 != charts.label[c] / 2) candidates.push_back(l);
  relabel(side, best_label(side, neighbour_charts(side, c), candidates));
  for (int f : side) cut_face[f] = 1;
  return true;
}

std::vector<int> Repairer::smaller_side(int c, const std::set<std::pair<int, int>>& cut) const {
  std::vector<int> part(ctx.num_faces(), -1);
  std::vector<std::vector<int>> parts;
  std::vector<double> area;
  for (int f0 : charts.faces[c]) {
    if (part[f0] >= 0) continue;
    parts.emplace_back(1, f0);
    area.push_back(0);
    part[f0] = int(parts.size()) - 1;
    for (size_t i = 0; i < parts.back().size(); ++i) {
      const int f = parts.back()[i];
      area.back() += ctx.area[f];
      for (int h = 3 * f; h < 3 * f + 3; ++h) {
        const int g = ctx.topo.twin[h] / 3;
        if (part[g] >= 0 || charts.face_chart[g] != c || separates(ctx, labels, h) ||
            cut.count(std::minmax(ctx.topo.from(h), ctx.topo.to(h))))
          continue;
        part[g] = part[f0];
        parts.back().push_back(g);
      }
    }
  }
  if (parts.size() < 2) return {};
  return parts[std::min_element(area.begin(), area.end()) - area.begin()];
}

int Repairer::chart_of_patch(const LayoutGraph& g, int p) const {
  return charts.face_chart[g.patches[p].faces.front()];
}

std::vector<int> Repairer::charts_of(const Error& e, const LayoutGraph& g) const {
  std::set<int> out;
  for (int p : e.patches)
    if (p >= 0 && p < g.num_patches()) out.insert(chart_of_patch(g, p));
  for (int a : e.arcs)
    if (a >= 0 && a < g.num_arcs() && g.arcs[a].left >= 0)
      out.insert({chart_of_patch(g, g.arcs[a].left), chart_of_patch(g, g.arcs[a].right)});
  if (e.code == ErrorCode::BadSeamValence)
    for (int v : e.vertices)
      if (v >= 0 && v < ctx.topo.num_vertices)
        for (int f : vertex_fan(ctx, v)) out.insert(charts.face_chart[f]);
  if (!e.edges.empty()) {
    const int h = ctx.topo.find(e.edges[0].first, e.edges[0].second);
    if (h >= 0)
      out.insert({charts.face_chart[h / 3], charts.face_chart[ctx.topo.twin[h] / 3]});
  }
  return {out.begin(), out.end()};
}

double Repairer::merge_cost(int c) const {
  const std::set<int> nbrs = neighbour_charts(charts.faces[c], c);
  double best = std::numeric_limits<double>::infinity();
  for (int n : nbrs)
    if (charts.label[n] != charts.label[c])
      best = std::min(best, relabel_cost(charts.faces[c], nbrs, charts.label[n]));
  return best - data_cost(ctx, charts.faces[c], charts.label[c]);
}

int Repairer::degenerate_choice(const std::vector<int>& cs) const {
  std::vector<std::pair<std::pair<char, double>, int>> order;
  for (int c : cs) order.push_back({{chart_has_cut[c], merge_cheapest ? merge_cost(c) : charts.area[c]}, c});
  std::sort(order.begin(), order.end());
  return order[repeats % order.size()].second;
}

bool Repairer::fix_from_report(const Report& report, const LayoutGraph& g) {
  std::vector<char> touched(charts.count(), 0);
  bool changed = false;
  for (const Error& e : report.errors) {
    const std::vector<int> cs = charts_of(e, g);
    if (cs.empty() || std::any_of(cs.begin(), cs.end(), [&](int c) { return touched[c]; }))
      continue;
    bool done = false;
    switch (e.code) {
      case ErrorCode::PatchWithHandle:
        done = cut_handle(cs[0]);
        if (done) fire("handle_cut");
        break;
      case ErrorCode::BadSeamValence:  // loose ends of locked seams (the others are fixed above)
        for (int v : e.vertices)
          if (boundary_valence(ctx, labels, v) == 1 && fix_dangling_seam(v)) done = true;
        if (done) fire("dangling_seam");
        break;
      case ErrorCode::SeamLoopWithoutNode:
        done = cs.size() == 2 && split_corner_free_loop(e, cs[0], cs[1]);
        if (done) fire("corner_free_loop");
        break;
      case ErrorCode::ForcedZeroArc:
      case ErrorCode::SelfLoopArc:
      case ErrorCode::ColoringConflict:
      case ErrorCode::OddPatchValence:
        done = merge_chart(degenerate_choice(cs));
        if (done) fire("degenerate_arc");
        break;
      default:
        break;
    }
    if (!done) continue;
    for (int c : cs) touched[c] = 1;
    changed = true;
  }
  return changed;
}

void Repairer::run() {
  const Labels initial = labels;
  Labels last_valid;
  std::set<size_t> seen;
  for (int round = 0; round < params.max_rounds && !cancelled(); ++round) {
    find_charts_now();
    if (!seen.insert(std::hash<std::string>()(std::string(labels.begin(), labels.end()))).second) ++repeats;
    if (fix_small_charts() || fix_opposite_charts() || fix_corners()) continue;
    LayoutGraph g;
    result.report = validate_seams(ctx, chart_seams(ctx, labels), params.graph, &g);
    if (!result.report.ok()) {
      if (!fix_from_report(result.report, g)) break;
      continue;
    }
    last_valid = labels;
    if (params.max_embed_rounds == 0) break;
    result.embedding_report = embedding_problems(ctx, labels, &g);
    result.embeds = result.embedding_report.ok();
    if (result.embeds || ++embed_rounds > params.max_embed_rounds) break;
    if (!fix_embedding(result.embedding_report, g)) break;
  }
  if (!last_valid.empty()) {
    labels.swap(last_valid);
    if (result.embeds && embed_rounds > 0) restore_charts(initial);
    result.valid = true;
    result.report = {};
    return;
  }
  result.report = validate_seams(ctx, chart_seams(ctx, labels), params.graph);
  result.valid = result.report.ok();
}


Report validate_seams(const Context& ctx, const RowMatrixX2i& seams,
                      const LayoutGraphOptions& options, LayoutGraph* graph) {
  LayoutGraphResult r = build_layout_graph(*ctx.V, *ctx.F, seams, options);
  if (r.report.ok()) {
    const ColoringResult c = color_arcs(r.graph, *ctx.V, *ctx.F);
    r.report.merge(c.report);
    if (c.report.ok()) r.report.merge(build_shape_space(r.graph, c.coloring).report);
  }
  if (graph) *graph = std::move(r.graph);
  return r.report;
}


namespace {

RepairResult repair_with(const Context& ctx, std::vector<int>& labels, const RepairParams& params,
                         bool merge_cheapest) {
  RepairResult result;
  Repairer r{ctx, labels, params, result, {}, std::vector<char>(labels.size(), 0), {}};
  r.merge_cheapest = merge_cheapest;
  r.run();
  return result;
}

// Valid and embedding (when checked) beats valid beats invalid.
int rank(const RepairResult& r, const RepairParams& params) {
  return r.valid + (r.valid && (r.embeds || params.max_embed_rounds == 0));
}

}  // namespace

// Merging the cheapest chart keeps distortion low but sometimes ends where merging the smallest
// converges (elephant); the second strategy runs only when the first falls short.
RepairResult repair_labels(const Context& ctx, std::vector<int>& labels,
                           const RepairParams& params) {
  const std::vector<int> start = labels;
  RepairResult first = repair_with(ctx, labels, params, true);
  if (rank(first, params) == 2) return first;
  std::vector<int> second_labels = start;
  RepairResult second = repair_with(ctx, second_labels, params, false);
  if (rank(second, params) <= rank(first, params)) return first;
  labels.swap(second_labels);
  return second;
}

}  // namespace polycube::proposal
