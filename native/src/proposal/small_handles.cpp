// Handles too small for a polycube tunnel: small_handles finds them (for the proposal's report),
// fill_small_handles removes them, the mesh clean-up a user asks for (scanning defects): each is
// cut along the shortest non-contractible loop of faces within its ball, and both sides are
// capped by a fan.
#include "proposal/proposal_internal.h"

#include "detail/unit_scale.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <numeric>
#include <set>
#include <unordered_map>

namespace polycube {

namespace proposal {

namespace {

// A ball holds a handle this much larger than max_area at most, when grown from a seed of the
// cover rather than from the handle's own centre (twice the radius).
constexpr double kSeedBallArea = 4.0;
// Up to this many candidate centres are all tried. More (every candidate vertex took 22 s at 89K
// triangles and 5 % of the area) are spaced out by balls of kCentreSpacing of max_area (radii an
// eighth of the handle's ball), each standing for those near it: a ball round the nearest holds
// the handle at most kCentreSlack times larger, and the smallest ball round the candidates the
// best centre stands for is taken. The search then stays linear in the mesh.
constexpr size_t kAllCandidates = 4096;
constexpr double kCentreSpacing = 1.0 / 64;
constexpr double kCentreSlack = 1.6;

// Balls of whole vertex rings round a vertex, grown a ring at a time, with the counts that give
// a ball's genus kept as its faces join: a ring costs its own faces, plus a walk round the
// ball's boundary where the Euler characteristic leaves room for a handle.
class Balls {
 public:
  explicit Balls(const Context& ctx)
      : ctx_(ctx), face_(ctx.num_faces(), -1), vertex_(ctx.topo.num_vertices, -1),
        faces_in_(ctx.topo.num_vertices, 0), walked_(3 * ctx.num_faces(), -1) {}

  // The first ball round v holding a handle, below max_area and free of `taken` faces (#F, or
  // empty); empty if none.
  std::vector<int> first_with_handle(int v, double max_area, const std::vector<char>& taken) {
    start(v);
    while (area_ < max_area) {
      if (!add_ring(taken)) return {};
      if (area_ < max_area && interior_v_ - interior_e_ + int(faces_.size()) <= 0 && genus() > 0)
        return faces_;
      if (next_ == verts_.size()) break;  // the whole mesh
    }
    return {};
  }

  // The vertices of the ball round v of whole rings up to max_area.
  const std::vector<int>& vertices_within(int v, double max_area) {
    start(v);
    while (area_ < max_area && next_ < verts_.size()) add_ring({});
    return verts_;
  }

 private:
  void start(int v) {
    ++id_;
    faces_.clear(), verts_.assign(1, v);
    vertex_[v] = id_, faces_in_[v] = 0;
    next_ = 0, area_ = 0, interior_v_ = interior_e_ = 0;
  }

  // Adds the faces round the vertices of the last ring; false if one is taken.
  bool add_ring(const std::vector<char>& taken) {
    for (const size_t end = verts_.size(); next_ < end; ++next_)
      for (int f : vertex_fan(ctx_, verts_[next_])) {
        if (face_[f] == id_) continue;
        if (!taken.empty() && taken[f]) return false;
        face_[f] = id_;
        faces_.push_back(f);
        area_ += ctx_.area[f];
        for (int h = 3 * f; h < 3 * f + 3; ++h) interior_e_ += face_[ctx_.topo.twin[h] / 3] == id_;
        for (int k = 0; k < 3; ++k) {
          const int u = (*ctx_.F)(f, k);
          if (vertex_[u] != id_) vertex_[u] = id_, faces_in_[u] = 0, verts_.push_back(u);
          interior_v_ += ++faces_in_[u] == ctx_.topo.out_start[u + 1] - ctx_.topo.out_start[u];
        }
      }
    return true;
  }

  // 2 - 2g = chi + loops, chi from the interior vertices and edges, as face_set_genus.
  int genus() {
    const auto outside = [&](int h) { return face_[ctx_.topo.twin[h] / 3] != id_; };
    const int loops = boundary_loops(ctx_, faces_, outside, [&](int h) {
      return walked_[h] != id_ && (walked_[h] = id_, true);
    });
    return (2 - (interior_v_ - interior_e_ + int(faces_.size())) - loops) / 2;
  }

  const Context& ctx_;
  std::vector<int> face_, vertex_, faces_in_, walked_;  // stamps (the ball's id), counts
  std::vector<int> faces_, verts_;
  size_t next_ = 0;  // first vertex of the ring not grown yet
  double area_ = 0;
  int interior_v_ = 0, interior_e_ = 0, id_ = 0;
};

// Vertices near a handle that fits below max_area: seeds cover the mesh with balls of half that
// area, and a seed's ball of kSeedBallArea times it holding a handle gives its vertices. The
// centre of every such handle's smallest ball is among them, at a cost linear in the mesh.
std::vector<int> handle_candidates(const Context& ctx, Balls& balls, double max_area) {
  std::vector<char> covered(ctx.topo.num_vertices, 0), candidate(ctx.topo.num_vertices, 0);
  std::vector<int> seeds;
  for (int v = 0; v < ctx.topo.num_vertices; ++v) {
    if (covered[v]) continue;
    seeds.push_back(v);
    for (int u : balls.vertices_within(v, 0.5 * max_area)) covered[u] = 1;
  }
  for (int s : seeds)
    for (int f : balls.first_with_handle(s, kSeedBallArea * max_area, {}))
      for (int k = 0; k < 3; ++k) candidate[(*ctx.F)(f, k)] = 1;
  std::vector<int> out;
  for (int v = 0; v < ctx.topo.num_vertices; ++v)
    if (candidate[v]) out.push_back(v);
  return out;
}

// The candidates in groups: the first of each stands for those within a ball of `area` round it.
std::vector<std::vector<int>> spaced_out(const Context& ctx, Balls& balls,
                                         const std::vector<int>& candidates, double area) {
  std::vector<char> free(ctx.topo.num_vertices, 0);
  for (int v : candidates) free[v] = 1;
  std::vector<std::vector<int>> out;
  for (int v : candidates) {
    if (!free[v]) continue;
    out.emplace_back();
    for (int u : balls.vertices_within(v, area))
      if (free[u]) free[u] = 0, out.back().push_back(u);
  }
  return out;
}

double ball_area(const Context& ctx, const std::vector<int>& faces) {
  double a = 0;
  for (int f : faces) a += ctx.area[f];
  return a;
}

struct Ball {
  std::vector<int> faces;  // empty: none found
  int centre = -1;         // index of its centre
};

// The smallest ball below max_area holding a handle round one of the centres, free of `taken`
// faces.
Ball smallest_ball(const Context& ctx, Balls& balls, const std::vector<int>& centres,
                   double max_area, const std::vector<char>& taken) {
  Ball best;
  double best_area = max_area;
  for (size_t k = 0; k < centres.size(); ++k) {
    std::vector<int> faces = balls.first_with_handle(centres[k], best_area, taken);
    if (faces.empty()) continue;
    best_area = ball_area(ctx, faces);
    best = {std::move(faces), int(k)};
  }
  return best;
}

}  // namespace

std::vector<std::vector<int>> small_handles(const Context& ctx, double max_area) {
  const int nv = ctx.topo.num_vertices, nf = ctx.num_faces();
  const int mesh_genus = (2 - (nv - 3 * nf / 2 + nf)) / 2;
  std::vector<std::vector<int>> out;
  if (mesh_genus <= 0) return out;
  Balls balls(ctx);
  const std::vector<int> candidates = handle_candidates(ctx, balls, max_area);
  const bool spaced = candidates.size() > kAllCandidates;
  std::vector<std::vector<int>> groups;  // the first of each stands for the others
  if (spaced) groups = spaced_out(ctx, balls, candidates, kCentreSpacing * max_area);
  else for (int v : candidates) groups.push_back({v});
  std::vector<int> centres;
  for (const std::vector<int>& g : groups) centres.push_back(g[0]);
  std::vector<char> taken(nf, 0);
  for (int round = 0; round < mesh_genus; ++round) {
    Ball best = smallest_ball(ctx, balls, centres, spaced ? kCentreSlack * max_area : max_area, taken);
    if (best.faces.empty()) break;
    if (const std::vector<int>& g = groups[best.centre]; g.size() > 1)
      if (Ball b = smallest_ball(ctx, balls, g, max_area, taken); !b.faces.empty()) best = std::move(b);
    for (int f : best.faces) taken[f] = 1;
    if (ball_area(ctx, best.faces) < max_area) out.push_back(std::move(best.faces));
  }
  return out;
}

}  // namespace proposal

namespace {

using proposal::Context;

// A closed dual path: faces in order, each sharing an edge with the next (the last with the
// first).
using FaceLoop = std::vector<int>;

// Which dual loops of a ball separate it, each told in O(its length): cutting the ball along
// every candidate loop made the search for the shortest one quadratic (elephant at 5 % of the
// area: 2.3 s; four times as many triangles: 264 s). A primal spanning tree T of the ball's
// vertices, a dual spanning tree of its faces across the other interior edges, and the edges X
// neither holds (Eppstein's tree-cotree; 2g + b of them for genus g and b boundary loops): the
// fundamental cycles of X in T span the ball's first homology, so by Lefschetz duality a closed
// dual loop separates the ball iff it crosses each of them an even number of times.
class BallCycles {
 public:
  BallCycles(const Context& ctx, const std::vector<int>& ball) : ctx_(ctx) {
    for (int f : ball)
      for (int h = 3 * f; h < 3 * f + 3; ++h) edge_.emplace(edge(h), int(edge_.size()));
    const std::vector<int> tree = primal_tree(ball);
    const std::vector<int> leftover = cotree_leftover(ball, tree);
    words_ = (leftover.size() + 63) / 64;
    crossings_.assign(edge_.size() * words_, 0);
    for (size_t i = 0; i < leftover.size(); ++i)
      for (int e : fundamental_cycle(leftover[i])) crossings_[e * words_ + i / 64] ^= uint64_t(1) << (i % 64);
  }

  bool separates(const FaceLoop& loop) const {
    std::vector<uint64_t> parity(words_, 0);
    for (size_t i = 0; i < loop.size(); ++i)
      for (int h = 3 * loop[i]; h < 3 * loop[i] + 3; ++h)
        if (ctx_.topo.twin[h] / 3 == loop[(i + 1) % loop.size()]) {
          const int e = edge_.at(edge(h));
          for (size_t w = 0; w < words_; ++w) parity[w] ^= crossings_[e * words_ + w];
        }
    return std::all_of(parity.begin(), parity.end(), [](uint64_t p) { return p == 0; });
  }

 private:
  int edge(int h) const { return std::min(h, ctx_.topo.twin[h]); }

  // Breadth-first over the ball's vertices along its edges: T, with each vertex's parent and
  // tree edge kept for the fundamental cycles. Returns #edges: 1 for the edges of T.
  std::vector<int> primal_tree(const std::vector<int>& ball) {
    std::unordered_map<int, std::vector<int>> out;  // vertex -> half-edges of the ball from it
    for (int f : ball)
      for (int h = 3 * f; h < 3 * f + 3; ++h) {
        out[ctx_.topo.from(h)].push_back(h);
        out[ctx_.topo.to(h)].push_back(h);
      }
    std::vector<int> in_tree(edge_.size(), 0);
    const int root = ctx_.topo.from(3 * ball[0]);
    up_[root] = {-1, -1};
    std::vector<int> queue{root};
    for (size_t i = 0; i < queue.size(); ++i)
      for (int h : out[queue[i]]) {
        const int v = ctx_.topo.from(h) == queue[i] ? ctx_.topo.to(h) : ctx_.topo.from(h);
        if (up_.count(v)) continue;
        const int e = edge_.at(edge(h));
        up_[v] = {queue[i], e};
        in_tree[e] = 1;
        queue.push_back(v);
      }
    return in_tree;
  }

  // Edges of the ball in neither T nor a dual spanning forest of its faces across the
  // interior edges outside T.
  std::vector<int> cotree_leftover(const std::vector<int>& ball, const std::vector<int>& in_tree) {
    std::unordered_map<int, int> face;  // ball face -> union-find slot
    for (int f : ball) face.emplace(f, int(face.size()));
    std::vector<int> root(ball.size());
    std::iota(root.begin(), root.end(), 0);
    const auto find = [&](int x) {
      while (root[x] != x) x = root[x] = root[root[x]];
      return x;
    };
    std::vector<int> leftover;
    for (const auto& [key, e] : edge_) {
      if (in_tree[e]) continue;
      const auto g = face.find(ctx_.topo.twin[key] / 3), f = face.find(key / 3);
      if (g != face.end() && f != face.end()) {
        const int a = find(f->second), b = find(g->second);
        if (a != b) {
          root[a] = b;
          continue;
        }
      }
      leftover.push_back(key);
    }
    return leftover;
  }

  // Local edge ids of the cycle the edge of half-edge h closes in T: both ends' tree paths to
  // the root, the part they share cancelling.
  std::vector<int> fundamental_cycle(int h) const {
    std::unordered_map<int, int> count;
    for (int v : {ctx_.topo.from(h), ctx_.topo.to(h)})
      for (auto up = up_.at(v); up.second >= 0; up = up_.at(up.first)) ++count[up.second];
    std::vector<int> out{edge_.at(edge(h))};
    for (const auto& [e, n] : count)
      if (n % 2) out.push_back(e);
    return out;
  }

  const Context& ctx_;
  std::unordered_map<int, int> edge_;  // edge (its lower half-edge) -> local id
  std::unordered_map<int, std::pair<int, int>> up_;  // vertex -> (parent in T, edge to it); -1 at the root
  size_t words_ = 0;
  std::vector<uint64_t> crossings_;    // #edges x words_: which fundamental cycles use the edge
};

// The sides of the strip of the loop's faces, as vertex cycles in the order of the faces kept;
// empty unless both are simple and no face of the strip touches one removed before (`gone`).
// Costs O(n log n) in the loop's length n: it runs on every candidate loop.
std::vector<std::vector<int>> strip_sides(const Context& ctx, const std::vector<char>& gone,
                                          const FaceLoop& loop) {
  FaceLoop strip = loop;
  std::sort(strip.begin(), strip.end());
  std::vector<int> sides;  // half-edges of the kept faces along the strip, in the loop's order
  for (int f : loop)
    for (int h = 3 * f; h < 3 * f + 3; ++h) {
      const int g = ctx.topo.twin[h];
      if (gone[g / 3]) return {};
      if (!std::binary_search(strip.begin(), strip.end(), g / 3)) sides.push_back(g);
    }
  std::vector<std::pair<int, int>> by_from;  // (from vertex, index in sides)
  for (size_t i = 0; i < sides.size(); ++i) by_from.emplace_back(ctx.topo.from(sides[i]), int(i));
  std::sort(by_from.begin(), by_from.end());
  for (size_t i = 1; i < by_from.size(); ++i)
    if (by_from[i].first == by_from[i - 1].first) return {};  // pinched: the strip touches itself
  const auto leaving = [&](int v) {  // the side half-edge leaving v (its index), or -1
    const auto it = std::lower_bound(by_from.begin(), by_from.end(), std::pair(v, -1));
    return it != by_from.end() && it->first == v ? it->second : -1;
  };
  std::vector<std::vector<int>> out;
  std::vector<char> seen(sides.size(), 0);
  for (size_t i0 = 0; i0 < sides.size(); ++i0) {
    if (seen[i0]) continue;
    out.emplace_back();
    for (int i = int(i0); i >= 0 && !seen[i]; i = leaving(ctx.topo.to(sides[i]))) {
      seen[i] = 1;
      out.back().push_back(ctx.topo.from(sides[i]));
    }
  }
  return out.size() == 2 ? out : std::vector<std::vector<int>>{};
}

// Removes the strip and caps both sides by a fan round a new vertex at their centre (ids from
// #V on).
void cut_and_cap(const Context& ctx, const FaceLoop& loop, std::vector<Eigen::Vector3d>& V,
                 std::vector<Eigen::Vector3i>& F, std::vector<char>& gone) {
  for (const std::vector<int>& side : strip_sides(ctx, gone, loop)) {
    Eigen::Vector3d centre = Eigen::Vector3d::Zero();
    for (int v : side) centre += ctx.V->row(v).transpose();
    const int c = ctx.topo.num_vertices + int(V.size());
    V.push_back(centre / double(side.size()));
    for (size_t i = 0; i < side.size(); ++i)  // the kept faces run a -> b; the cap b -> a
      F.emplace_back(side[(i + 1) % side.size()], side[i], c);
  }
  for (int f : loop) gone[f] = 1;
}

// Roots of the loop search: every face of a ball of up to kLoopRoots faces; in a larger one a
// cover by dual balls of `rings` rings, about kLoopRoots of them (each root's tree costs the
// whole ball: all 5,000 faces of one took 4 s). The loop found is then at most 2 * rings faces
// longer than the shortest.
constexpr int kLoopRoots = 1024;
std::vector<int> loop_roots(const Context& ctx, const std::vector<int>& ball,
                            const std::vector<char>& in_ball) {
  const int rings = int(std::sqrt(double(ball.size()) / kLoopRoots));
  if (rings == 0) return ball;
  std::vector<int> roots, ring(ctx.num_faces(), -1);  // rings from the nearest root so far
  for (int root : ball) {
    if (ring[root] >= 0) continue;
    roots.push_back(root);
    std::vector<int> queue{root};
    ring[root] = 0;
    for (size_t i = 0; i < queue.size(); ++i)
      for (int h = 3 * queue[i]; h < 3 * queue[i] + 3 && ring[queue[i]] < rings; ++h) {
        const int g = ctx.topo.twin[h] / 3;
        if (in_ball[g] && (ring[g] < 0 || ring[g] > ring[queue[i]] + 1))
          ring[g] = ring[queue[i]] + 1, queue.push_back(g);
      }
  }
  return roots;
}

// The shortest non-contractible dual loop of the ball that `cuts` accepts: from each of its
// faces a breadth-first tree, closed by each non-tree edge in order of length (Erickson and
// Har-Peled's search for a shortest non-separating cycle). Empty if the ball has none.
template <class Cuts>
FaceLoop shortest_loop(const Context& ctx, const std::vector<int>& ball, const Cuts& cuts) {
  const int nf = ctx.num_faces();
  std::vector<char> in_ball(nf, 0);
  for (int f : ball) in_ball[f] = 1;
  std::vector<int> parent(nf, -1), depth(nf, -1);
  const BallCycles cycles(ctx, ball);
  FaceLoop best;
  for (int root : loop_roots(ctx, ball, in_ball)) {
    for (int f : ball) depth[f] = -1;
    std::vector<int> queue{root};
    depth[root] = 0, parent[root] = -1;
    for (size_t i = 0; i < queue.size(); ++i)
      for (int h = 3 * queue[i]; h < 3 * queue[i] + 3; ++h) {
        const int g = ctx.topo.twin[h] / 3;
        if (in_ball[g] && depth[g] < 0) depth[g] = depth[queue[i]] + 1, parent[g] = queue[i], queue.push_back(g);
      }
    std::vector<std::pair<int, int>> closing;  // (length, half-edge) of the non-tree edges
    for (int f : queue)
      for (int h = 3 * f; h < 3 * f + 3; ++h) {
        const int g = ctx.topo.twin[h] / 3;
        if (in_ball[g] && f < g && parent[g] != f && parent[f] != g)
          closing.emplace_back(depth[f] + depth[g] + 1, h);
      }
    std::sort(closing.begin(), closing.end());
    for (auto [length, h] : closing) {
      if (!best.empty() && length >= int(best.size())) break;
      FaceLoop up_f, up_g;  // tree paths to the root, cut at their common ancestor
      for (int x = h / 3; x >= 0; x = parent[x]) up_f.push_back(x);
      for (int x = ctx.topo.twin[h] / 3; x >= 0; x = parent[x]) up_g.push_back(x);
      while (up_f.size() > 1 && up_g.size() > 1 && up_f[up_f.size() - 2] == up_g[up_g.size() - 2])
        up_f.pop_back(), up_g.pop_back();
      up_g.pop_back();
      FaceLoop loop(up_f.rbegin(), up_f.rend());
      loop.insert(loop.end(), up_g.begin(), up_g.end());
      if (cycles.separates(loop) || !cuts(loop)) continue;
      best = std::move(loop);
      break;
    }
  }
  return best;
}

}  // namespace

FilledMesh fill_small_handles(const RowMatrixX3d& V, const RowMatrixX3i& F,
                              const FillHandlesOptions& options) {
  if (const int k = detail::unit_exponent(V, F)) {  // at unit scale; the kept vertices as given
    FilledMesh m = fill_small_handles(detail::scaled(V, k), F, options);
    m.V = detail::scaled(m.V, -k);
    for (int v = 0; v < m.V.rows(); ++v)
      if (m.old_vertex[v] >= 0) m.V.row(v) = V.row(m.old_vertex[v]);
    return m;
  }
  FilledMesh out;
  out.V = V, out.F = F;
  out.old_vertex = Eigen::VectorXi::LinSpaced(V.rows(), 0, int(V.rows()) - 1);
  out.report = proposal::check_closed_mesh(V, F);
  if (!out.report.ok()) return out;
  const Context ctx = proposal::make_context(V, F, Eigen::Matrix3d::Identity(), RowMatrixX2i(0, 2), 0.2);
  std::vector<Eigen::Vector3d> caps_v;
  std::vector<Eigen::Vector3i> caps_f;
  std::vector<char> gone(F.rows(), 0);
  const std::vector<std::vector<int>> balls = proposal::small_handles(ctx, options.max_area);
  options.progress(0, int(balls.size()));
  for (size_t k = 0; k < balls.size(); ++k) {
    const FaceLoop loop =
        shortest_loop(ctx, balls[k], [&](const FaceLoop& l) { return !strip_sides(ctx, gone, l).empty(); });
    if (!loop.empty()) cut_and_cap(ctx, loop, caps_v, caps_f, gone), ++out.filled;
    options.progress(int(k) + 1, int(balls.size()));
  }
  if (out.filled == 0) return out;
  // Kept faces, then the caps; vertices no kept face uses are dropped, the rest keep their order.
  const int nv = int(V.rows());
  std::vector<Eigen::Vector3i> faces;
  for (int f = 0; f < F.rows(); ++f)
    if (!gone[f]) faces.push_back(F.row(f).transpose());
  faces.insert(faces.end(), caps_f.begin(), caps_f.end());
  std::vector<int> new_id(nv + int(caps_v.size()), -1);
  for (const Eigen::Vector3i& f : faces)
    for (int k = 0; k < 3; ++k) new_id[f[k]] = 0;
  int count = 0;
  for (int& id : new_id)
    if (id == 0) id = count++;
  out.V.resize(count, 3);
  out.old_vertex.setConstant(count, -1);
  for (int v = 0; v < nv + int(caps_v.size()); ++v) {
    if (new_id[v] < 0) continue;
    out.V.row(new_id[v]) = v < nv ? Eigen::RowVector3d(V.row(v)) : caps_v[v - nv].transpose();
    if (v < nv) out.old_vertex[new_id[v]] = v;
  }
  out.F.resize(int(faces.size()), 3);
  for (size_t i = 0; i < faces.size(); ++i)
    for (int k = 0; k < 3; ++k) out.F(int(i), k) = new_id[faces[i][k]];
  return out;
}

RowMatrixX2i kept_edges(const FilledMesh& filled, const RowMatrixX2i& edges) {
  int n = filled.old_vertex.size() ? filled.old_vertex.maxCoeff() + 1 : 0;
  if (edges.size()) n = std::max(n, edges.maxCoeff() + 1);
  std::vector<int> new_id(n, -1);
  for (int v = 0; v < filled.old_vertex.size(); ++v)
    if (filled.old_vertex[v] >= 0) new_id[filled.old_vertex[v]] = v;
  std::set<std::pair<int, int>> mesh_edges;
  for (int f = 0; f < filled.F.rows(); ++f)
    for (int k = 0; k < 3; ++k) {
      const int a = filled.F(f, k), b = filled.F(f, (k + 1) % 3);
      mesh_edges.emplace(std::min(a, b), std::max(a, b));
    }
  std::vector<std::pair<int, int>> kept;
  for (int e = 0; e < edges.rows(); ++e) {
    const int a = edges(e, 0) >= 0 ? new_id[edges(e, 0)] : -1, b = edges(e, 1) >= 0 ? new_id[edges(e, 1)] : -1;
    if (a >= 0 && b >= 0 && mesh_edges.count({std::min(a, b), std::max(a, b)})) kept.emplace_back(a, b);
  }
  RowMatrixX2i out(Eigen::Index(kept.size()), 2);
  for (size_t e = 0; e < kept.size(); ++e) out.row(Eigen::Index(e)) << kept[e].first, kept[e].second;
  return out;
}

}  // namespace polycube
