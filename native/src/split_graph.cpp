#include "split_graph.h"

#include <algorithm>
#include <numeric>
#include <queue>

namespace polycube::detail {

namespace {

// ---------------------------------------------------------------------------------------------
// Alg. 2
//
// Drawn in the plane, a patch p with normal c3 has its outer loop counter-clockwise (p on the
// left) and its holes clockwise. Two c1 arcs of the outer loop, a1 (traversed s1 -> t1, "top")
// and a2 (s2 -> t2, "bottom"), receive one virtual node per hole: q_h on a1, r_h on a2, ordered
// q_0, q_1, ... along a1 and ..., r_1, r_0 along a2. Hole h's chosen c2 arc b_h runs from v1
// to v2 in the hole's traversal; the ropes are v1 -> q_h and v2 -> r_h, both of axis c2, so
// a rope, b_h and the other rope cut p along one straight c2 line from a1 to a2. The n holes
// cut p into n + 1 disks F_0 .. F_n, F_f lying between hole f-1 and hole f.
//
// No pinning equation is needed. The paper's ropes "freely move along the boundary"; a virtual
// node free to slide along a1 would add one degree of freedom per hole. But a rope has axis c2,
// so it changes only c2: q_h keeps v1's c1 coordinate and p's offset (c3), and takes a1's c2.
// Every node of G' is thus placed by the offsets, W's kernel is exactly the exact 1-forms, and
// nullity(W) = |P| - 3 (tested on every test graph, holes and genus 1..3 included).
// ---------------------------------------------------------------------------------------------

struct HoleCut {
  int b_pos = -1;                       // position of the hole's c2 arc in its loop
  int top = -1, bottom = -1;            // virtual nodes q_h, r_h
  int rope_top = -1, rope_bottom = -1;  // arcs v1 -> q_h, v2 -> r_h
};

struct PatchCut {
  int patch = -1;
  int pos1 = -1, pos2 = -1;  // positions of a1, a2 in the outer loop
  std::vector<HoleCut> holes;
};

// Virtual nodes along each original arc, and the pieces the arc is split into.
struct ArcSplits {
  std::vector<std::array<std::vector<int>, 2>> side;  // #A: per side (left, right) in that
                                                      // side's traversal order
  std::vector<std::vector<int>> points;  // #A: nodes along u -> v, u and v included
  std::vector<std::vector<int>> pieces;  // #A: arcs of A' along u -> v
  std::vector<int> point_index;          // #N': index of a virtual node in its arc's points
};

// node_patch is sized for all virtual nodes up front; `next` is the first unused row.
int add_node(SplitGraph& g, int& next, const Eigen::RowVector3i& patches) {
  g.node_patch.row(next) = patches;
  return next++;
}

int add_arc(SplitGraph& g, int u, int v, int axis) {
  g.arc_nodes.push_back({u, v});
  g.arc_axis.push_back(axis);
  return g.num_arcs() - 1;
}

int side_of(const Loop& loop, int pos) { return loop.dirs[pos] > 0 ? 0 : 1; }

// Chooses a1, a2 and the holes' c2 arcs of patch p, adds virtual nodes and ropes.
PatchCut cut_patch(const LayoutGraph& graph, const Coloring& col, int p, SplitGraph& g,
                   int& next_node, ArcSplits& splits) {
  const Patch& patch = graph.patches[p];
  const Loop& outer = patch.loops[0];
  POLYCUBE_REQUIRE(outer.arcs.size() >= 4, "outer loop of a patch with holes has < 4 arcs");
  const int c3 = col.patch_axis[p];
  const int c1 = col.arc_axis[outer.arcs[0]];
  const int c2 = 3 - c1 - c3;
  PatchCut cut;
  cut.patch = p;
  cut.pos1 = 0;
  cut.pos2 = 2;  // loops alternate axes, so the arc two steps on is c1 too
  const int a1 = outer.arcs[cut.pos1], a2 = outer.arcs[cut.pos2];
  POLYCUBE_REQUIRE(col.arc_axis[a2] == c1, "outer loop does not alternate its axes");
  // The end of a c2 rope from hole node v on outer arc a: v's c1, a's c2, p's c3.
  auto on_rope = [&](int v, int a) {
    Eigen::RowVector3i patches;
    patches[c1] = g.node_patch(v, c1);
    patches[c2] = g.node_patch(graph.arcs[a].u, c2);
    patches[c3] = p;
    return patches;
  };
  std::vector<int> bottoms;
  for (size_t h = 1; h < patch.loops.size(); ++h) {
    const Loop& hole = patch.loops[h];
    HoleCut hc;
    for (size_t i = 0; i < hole.arcs.size() && hc.b_pos < 0; ++i)
      if (col.arc_axis[hole.arcs[i]] == c2) hc.b_pos = int(i);
    POLYCUBE_REQUIRE(hc.b_pos >= 0, "inner loop without an arc of its patch's second axis");
    const int v1 = hole.nodes[hc.b_pos];
    const int v2 = hole.nodes[(hc.b_pos + 1) % hole.nodes.size()];
    hc.top = add_node(g, next_node, on_rope(v1, a1));
    hc.bottom = add_node(g, next_node, on_rope(v2, a2));
    hc.rope_top = add_arc(g, v1, hc.top, c2);
    hc.rope_bottom = add_arc(g, v2, hc.bottom, c2);
    splits.side[a1][side_of(outer, cut.pos1)].push_back(hc.top);
    bottoms.push_back(hc.bottom);
    cut.holes.push_back(hc);
  }
  // Along a2's traversal the bottom nodes come in reverse hole order.
  auto& s2 = splits.side[a2][side_of(outer, cut.pos2)];
  s2.insert(s2.end(), bottoms.rbegin(), bottoms.rend());
  return cut;
}

// Splits every original arc at its virtual nodes: the first piece keeps the arc's id.
void split_arcs(const LayoutGraph& graph, SplitGraph& g, ArcSplits& splits) {
  splits.point_index.assign(g.num_nodes(), -1);
  for (int a = 0; a < graph.num_arcs(); ++a) {
    auto& pts = splits.points[a];
    pts.push_back(graph.arcs[a].u);
    pts.insert(pts.end(), splits.side[a][0].begin(), splits.side[a][0].end());
    pts.insert(pts.end(), splits.side[a][1].rbegin(), splits.side[a][1].rend());
    pts.push_back(graph.arcs[a].v);
    g.arc_nodes[a][1] = pts[1];
    splits.pieces[a].push_back(a);
    for (size_t k = 1; k + 1 < pts.size(); ++k) {
      splits.point_index[pts[k]] = int(k);
      splits.pieces[a].push_back(add_arc(g, pts[k], pts[k + 1], g.arc_axis[a]));
    }
  }
}

// Appends the pieces of arc a between its points `from` and `to` (indices into points[a]).
void walk(const ArcSplits& s, int a, int from, int to, std::vector<HalfArc>& out) {
  for (int k = from; k < to; ++k) out.push_back({s.pieces[a][k], +1});
  for (int k = from - 1; k >= to; --k) out.push_back({s.pieces[a][k], -1});
}

int last_point(const ArcSplits& s, int a) { return int(s.points[a].size()) - 1; }

// Appends the whole arc in direction dir.
void walk_full(const ArcSplits& s, int a, int dir, std::vector<HalfArc>& out) {
  if (dir > 0)
    walk(s, a, 0, last_point(s, a), out);
  else
    walk(s, a, last_point(s, a), 0, out);
}

// Appends the arcs of a loop at positions first, first+1, ... (cyclically), count of them.
void walk_loop(const ArcSplits& s, const Loop& loop, int first, int count,
               std::vector<HalfArc>& out) {
  const int m = int(loop.arcs.size());
  for (int i = 0; i < count; ++i) {
    const int pos = (first + i) % m;
    walk_full(s, loop.arcs[pos], loop.dirs[pos], out);
  }
}

// Disk F_f of a cut patch (see the banner): a1 segment, then hole f's c2 side or the outer loop
// down to a2, a2 segment, then hole f-1's other side or the outer loop back up to a1.
std::vector<HalfArc> cut_face(const LayoutGraph& graph, const ArcSplits& s, const PatchCut& cut,
                              int f) {
  const Patch& patch = graph.patches[cut.patch];
  const Loop& outer = patch.loops[0];
  const int m = int(outer.arcs.size()), n = int(cut.holes.size());
  const int a1 = outer.arcs[cut.pos1], a2 = outer.arcs[cut.pos2];
  const int s1 = outer.dirs[cut.pos1] > 0 ? 0 : last_point(s, a1), t1 = last_point(s, a1) - s1;
  const int s2 = outer.dirs[cut.pos2] > 0 ? 0 : last_point(s, a2), t2 = last_point(s, a2) - s2;
  auto top = [&](int h) { return s.point_index[cut.holes[h].top]; };
  auto bottom = [&](int h) { return s.point_index[cut.holes[h].bottom]; };
  std::vector<HalfArc> face;
  walk(s, a1, f == 0 ? s1 : top(f - 1), f == n ? t1 : top(f), face);
  if (f < n) {
    const HoleCut& hc = cut.holes[f];
    const Loop& hole = patch.loops[f + 1];
    face.push_back({hc.rope_top, -1});
    walk_full(s, hole.arcs[hc.b_pos], hole.dirs[hc.b_pos], face);
    face.push_back({hc.rope_bottom, +1});
  } else {
    walk_loop(s, outer, cut.pos1 + 1, (cut.pos2 - cut.pos1 - 1 + m) % m, face);
  }
  walk(s, a2, f == n ? s2 : bottom(f), f == 0 ? t2 : bottom(f - 1), face);
  if (f > 0) {
    const HoleCut& hc = cut.holes[f - 1];
    const Loop& hole = patch.loops[f];
    face.push_back({hc.rope_bottom, -1});
    walk_loop(s, hole, hc.b_pos + 1, int(hole.arcs.size()) - 1, face);
    face.push_back({hc.rope_top, +1});
  } else {
    walk_loop(s, outer, cut.pos2 + 1, (cut.pos1 - cut.pos2 - 1 + m) % m, face);
  }
  return face;
}

// ---------------------------------------------------------------------------------------------
// Tree-cotree
// ---------------------------------------------------------------------------------------------

struct NodeTree {
  std::vector<int> parent_arc;  // #N', -1 at the root
  std::vector<int> depth;       // #N'
};

NodeTree bfs_tree(const SplitGraph& g) {
  std::vector<std::vector<int>> node_arcs(g.num_nodes());
  for (int a = 0; a < g.num_arcs(); ++a)
    for (int n : g.arc_nodes[a]) node_arcs[n].push_back(a);
  NodeTree t{std::vector<int>(g.num_nodes(), -1), std::vector<int>(g.num_nodes(), -1)};
  std::queue<int> queue;
  t.depth[0] = 0;
  queue.push(0);
  while (!queue.empty()) {
    const int n = queue.front();
    queue.pop();
    for (int a : node_arcs[n]) {
      const int m = g.arc_nodes[a][0] == n ? g.arc_nodes[a][1] : g.arc_nodes[a][0];
      if (t.depth[m] >= 0) continue;
      t.depth[m] = t.depth[n] + 1;
      t.parent_arc[m] = a;
      queue.push(m);
    }
  }
  for (int d : t.depth) POLYCUBE_REQUIRE(d >= 0, "the graph G' is not connected");
  return t;
}

int find_root(std::vector<int>& parent, int x) {
  while (parent[x] != x) x = parent[x] = parent[parent[x]];
  return x;
}

// Arcs in neither the node tree nor the dual spanning tree (over faces).
std::vector<int> leftover_arcs(const SplitGraph& g, const NodeTree& tree) {
  std::vector<int> in_tree(g.num_arcs(), 0), left(g.num_arcs(), -1), right(g.num_arcs(), -1);
  for (int pa : tree.parent_arc)
    if (pa >= 0) in_tree[pa] = 1;
  for (int f = 0; f < g.num_faces(); ++f)
    for (const HalfArc& h : g.faces[f]) (h.dir > 0 ? left : right)[h.arc] = f;
  std::vector<int> dual(g.num_faces());
  std::iota(dual.begin(), dual.end(), 0);
  std::vector<int> leftover;
  for (int a = 0; a < g.num_arcs(); ++a) {
    if (in_tree[a]) continue;
    POLYCUBE_REQUIRE(left[a] >= 0 && right[a] >= 0, "an arc of G' without two sides");
    const int x = find_root(dual, left[a]), y = find_root(dual, right[a]);
    if (x != y)
      dual[x] = y;
    else
      leftover.push_back(a);
  }
  return leftover;
}

// Step from node n to its tree parent.
HalfArc up(const SplitGraph& g, const NodeTree& t, int n) {
  const int a = t.parent_arc[n];
  return {a, g.arc_nodes[a][0] == n ? +1 : -1};
}

int other_end(const SplitGraph& g, const HalfArc& h) {
  return g.arc_nodes[h.arc][h.dir > 0 ? 1 : 0];
}

// The leftover arc u -> v, then the tree path v -> lca -> u.
std::vector<HalfArc> close_through_tree(const SplitGraph& g, const NodeTree& t, int arc) {
  int x = g.arc_nodes[arc][1], y = g.arc_nodes[arc][0];
  std::vector<HalfArc> from_v{{arc, +1}}, to_u;  // to_u is built backwards from u
  while (x != y) {
    if (t.depth[x] >= t.depth[y]) {
      from_v.push_back(up(g, t, x));
      x = other_end(g, from_v.back());
    } else {
      const HalfArc h = up(g, t, y);
      to_u.push_back({h.arc, -h.dir});
      y = other_end(g, h);
    }
  }
  from_v.insert(from_v.end(), to_u.rbegin(), to_u.rend());
  return from_v;
}

}  // namespace

SplitGraph split_inner_loops(const LayoutGraph& graph, const Coloring& coloring,
                             const RowMatrixX3i& node_patch) {
  SplitGraph g;
  int holes = 0;
  for (const Patch& patch : graph.patches) holes += int(patch.loops.size()) - 1;
  g.node_patch.resize(node_patch.rows() + 2 * holes, 3);
  g.node_patch.topRows(node_patch.rows()) = node_patch;
  int next_node = int(node_patch.rows());
  for (const Arc& a : graph.arcs) g.arc_nodes.push_back({a.u, a.v});
  g.arc_axis = coloring.arc_axis;
  ArcSplits splits;
  splits.side.resize(graph.num_arcs());
  splits.points.resize(graph.num_arcs());
  splits.pieces.resize(graph.num_arcs());
  std::vector<PatchCut> cuts;
  for (int p = 0; p < graph.num_patches(); ++p)
    if (graph.patches[p].loops.size() > 1)
      cuts.push_back(cut_patch(graph, coloring, p, g, next_node, splits));
  split_arcs(graph, g, splits);
  size_t next_cut = 0;
  for (int p = 0; p < graph.num_patches(); ++p) {
    if (next_cut < cuts.size() && cuts[next_cut].patch == p) {
      const PatchCut& cut = cuts[next_cut++];
      for (int f = 0; f <= int(cut.holes.size()); ++f) {
        g.faces.push_back(cut_face(graph, splits, cut, f));
        g.face_patch.push_back(p);
      }
    } else {
      const Loop& loop = graph.patches[p].loops[0];
      g.faces.emplace_back();
      walk_loop(splits, loop, 0, int(loop.arcs.size()), g.faces.back());
      g.face_patch.push_back(p);
    }
  }
  return g;
}

std::vector<std::vector<HalfArc>> homology_loops(const SplitGraph& g) {
  const NodeTree tree = bfs_tree(g);
  std::vector<std::vector<HalfArc>> loops;
  for (int a : leftover_arcs(g, tree)) loops.push_back(close_through_tree(g, tree, a));
  return loops;
}

}  // namespace polycube::detail
