// Clean arcs: a graph-cut boundary follows the triangles it separates and zig-zags where the
// normals are ambiguous. Each arc is replaced by the shortest edge path between its two nodes
// inside a corridor of its two charts, and the corridor is relabeled on either side of it.
#include "proposal/proposal_internal.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <queue>
#include <set>

namespace polycube::proposal {

namespace {

struct Corridor {
  std::vector<int> faces;        // faces of the two charts near the arc
  std::vector<char> in;          // #F membership
  std::vector<char> free_vertex; // #V: every face around it is in the corridor
};

std::vector<int> faces_around(const Context& ctx, int v) {
  std::vector<int> out;
  for (int k = ctx.topo.out_start[v]; k < ctx.topo.out_start[v + 1]; ++k)
    out.push_back(ctx.topo.out_he[k] / 3);
  return out;
}

Corridor make_corridor(const Context& ctx, const std::vector<int>& face_patch, const Arc& arc,
                       int rings) {
  Corridor c;
  c.in.assign(ctx.num_faces(), 0);
  c.free_vertex.assign(ctx.topo.num_vertices, 0);
  std::vector<int> ring(ctx.topo.num_vertices, -1), verts = arc.vertices;
  for (int v : verts) ring[v] = 0;
  for (size_t i = 0; i < verts.size(); ++i) {
    const int v = verts[i];
    for (int f : faces_around(ctx, v)) {
      if (face_patch[f] != arc.left && face_patch[f] != arc.right) continue;
      if (!c.in[f]) c.in[f] = 1, c.faces.push_back(f);
      if (ring[v] + 1 >= rings) continue;
      for (int k = 0; k < 3; ++k) {
        const int w = (*ctx.F)(f, k);
        if (ring[w] < 0) ring[w] = ring[v] + 1, verts.push_back(w);
      }
    }
  }
  for (int v : verts) {
    const std::vector<int> fs = faces_around(ctx, v);
    c.free_vertex[v] = std::all_of(fs.begin(), fs.end(), [&](int f) { return c.in[f]; });
  }
  return c;
}

// Dijkstra from the arc's first vertex to its last over corridor edges, through free vertices;
// an edge on a sharp feature costs feature_cost times its length.
std::vector<int> shortest_path(const Context& ctx, const Corridor& c, int from, int to,
                               const ProposalOptions::Arcs& options) {
  const double sharp_below = std::cos(options.feature_angle * M_PI / 180);  // n_f . n_g
  const RowMatrixX3d& V = *ctx.V;
  std::vector<double> dist(ctx.topo.num_vertices, std::numeric_limits<double>::infinity());
  std::vector<int> prev(ctx.topo.num_vertices, -1);
  using Item = std::pair<double, int>;
  std::priority_queue<Item, std::vector<Item>, std::greater<Item>> heap;
  dist[from] = 0;
  heap.emplace(0.0, from);
  while (!heap.empty()) {
    const auto [d, v] = heap.top();
    heap.pop();
    if (d > dist[v]) continue;
    if (v == to) break;
    if (v != from && !c.free_vertex[v]) continue;
    for (int k = ctx.topo.out_start[v]; k < ctx.topo.out_start[v + 1]; ++k) {
      const int h = ctx.topo.out_he[k], w = ctx.topo.to(h);
      if (!c.in[h / 3] || !c.in[ctx.topo.twin[h] / 3]) continue;
      if (w != to && !c.free_vertex[w]) continue;
      const bool sharp = ctx.normals.row(h / 3).dot(ctx.normals.row(ctx.topo.twin[h] / 3)) < sharp_below;
      const double nd = d + (sharp ? options.feature_cost : 1.0) * (V.row(w) - V.row(v)).norm();
      if (nd < dist[w]) dist[w] = nd, prev[w] = v, heap.emplace(nd, w);
    }
  }
  std::vector<int> path;
  if (prev[to] < 0) return path;
  for (int v = to; v >= 0; v = prev[v]) path.push_back(v);
  std::reverse(path.begin(), path.end());
  return path;
}

// The corridor cut along the path into components, each given the patch most of its faces
// had. Fails (empty result) unless the path separates the two patches exactly and only faces
// strictly inside the corridor change.
std::vector<int> split_corridor(const Context& ctx, const Corridor& c,
                                const std::vector<int>& face_patch, const std::vector<int>& path) {
  std::set<std::pair<int, int>> cut;
  for (size_t i = 0; i + 1 < path.size(); ++i)
    cut.emplace(std::min(path[i], path[i + 1]), std::max(path[i], path[i + 1]));
  auto on_path = [&](int h) {
    const int a = ctx.topo.from(h), b = ctx.topo.to(h);
    return cut.count({std::min(a, b), std::max(a, b)}) > 0;
  };
  std::vector<int> patch(ctx.num_faces(), -1), stack;
  for (int f0 : c.faces) {
    if (patch[f0] >= 0) continue;
    std::vector<int> comp = {f0};
    patch[f0] = 0;
    for (size_t i = 0; i < comp.size(); ++i)
      for (int h = 3 * comp[i]; h < 3 * comp[i] + 3; ++h) {
        const int g = ctx.topo.twin[h] / 3;
        if (!c.in[g] || patch[g] >= 0 || on_path(h)) continue;
        patch[g] = 0;
        comp.push_back(g);
      }
    std::map<int, int> votes;
    for (int f : comp) ++votes[face_patch[f]];
    const int p = std::max_element(votes.begin(), votes.end(), [](auto x, auto y) {
                    return x.second < y.second;
                  })->first;
    for (int f : comp) patch[f] = p;
  }
  // A changed face at the corridor's rim (or touching a third chart anywhere but at the two
  // nodes) would move a boundary that is not this arc.
  for (int f : c.faces) {
    if (patch[f] == face_patch[f]) continue;
    for (int k = 0; k < 3; ++k) {
      const int w = (*ctx.F)(f, k);
      if (!c.in[ctx.topo.twin[3 * f + k] / 3]) return {};
      if (!c.free_vertex[w] && w != path.front() && w != path.back()) return {};
    }
  }
  for (size_t i = 0; i + 1 < path.size(); ++i) {
    const int h = ctx.topo.find(path[i], path[i + 1]);
    if (patch[h / 3] == patch[ctx.topo.twin[h] / 3]) return {};
  }
  return patch;
}

}  // namespace

int straighten_arcs(const Context& ctx, const LayoutGraph& graph, std::vector<int>& labels,
                    const ProposalOptions::Arcs& options) {
  std::vector<int> face_patch(graph.face_patch.data(),
                              graph.face_patch.data() + graph.face_patch.size());
  std::vector<int> patch_label(graph.num_patches());
  for (int p = 0; p < graph.num_patches(); ++p) patch_label[p] = labels[graph.patches[p].faces[0]];
  int changed = 0;
  for (const Arc& arc : graph.arcs) {
    bool locked = false;
    for (size_t i = 0; i + 1 < arc.vertices.size(); ++i)
      locked |= bool(ctx.locked[ctx.topo.find(arc.vertices[i], arc.vertices[i + 1])]);
    if (locked) continue;
    const Corridor c = make_corridor(ctx, face_patch, arc, options.corridor_rings);
    const std::vector<int> path = shortest_path(ctx, c, arc.vertices.front(), arc.vertices.back(), options);
    if (path.size() < 2 || path == arc.vertices) continue;
    const std::vector<int> patch = split_corridor(ctx, c, face_patch, path);
    if (patch.empty()) continue;
    for (int f : c.faces) face_patch[f] = patch[f], labels[f] = patch_label[patch[f]];
    ++changed;
  }
  return changed;
}

}  // namespace polycube::proposal
