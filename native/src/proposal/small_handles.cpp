// Handles too small for a polycube tunnel: small_handles finds them (for the proposal's report),
// fill_small_handles removes them, the mesh clean-up a user asks for (scanning defects): each is
// cut along the shortest non-contractible loop of faces within its ball, and both sides are
// capped by a fan.
#include "proposal/proposal_internal.h"

#include <algorithm>
#include <numeric>

namespace polycube {

namespace proposal {

namespace {

// A ball holds a handle this much larger than max_area at most, when grown from a seed of the
// cover rather than from the handle's own centre (twice the radius).
constexpr double kSeedBallArea = 4.0;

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

}  // namespace

std::vector<std::vector<int>> small_handles(const Context& ctx, double max_area) {
  const int nv = ctx.topo.num_vertices, nf = ctx.num_faces();
  const int mesh_genus = (2 - (nv - 3 * nf / 2 + nf)) / 2;
  std::vector<std::vector<int>> out;
  if (mesh_genus <= 0) return out;
  Balls balls(ctx);
  const std::vector<int> candidates = handle_candidates(ctx, balls, max_area);
  std::vector<char> taken(nf, 0);
  while (int(out.size()) < mesh_genus) {
    std::vector<int> best;
    double best_area = max_area;
    for (int v : candidates) {
      std::vector<int> faces = balls.first_with_handle(v, best_area, taken);
      if (faces.empty()) continue;
      best_area = 0;
      for (int f : faces) best_area += ctx.area[f];
      best = std::move(faces);
    }
    if (best.empty()) break;
    for (int f : best) taken[f] = 1;
    out.push_back(std::move(best));
  }
  return out;
}

}  // namespace proposal

namespace {

using proposal::Context;

// A closed dual path: faces in order, each sharing an edge with the next (the last with the
// first).
using FaceLoop = std::vector<int>;

// Whether cutting the ball along the loop splits its vertices: a separating loop leaves the two
// ends of every edge it crosses on its two sides, a non-contractible one keeps them joined.
// Costs O(n log n) in the ball's size n, whatever the mesh's.
bool separates_ball(const Context& ctx, const std::vector<int>& ball, const FaceLoop& loop) {
  std::vector<int> crossed;  // half-edges between consecutive faces of the loop, both ways
  for (size_t i = 0; i < loop.size(); ++i)
    for (int h = 3 * loop[i]; h < 3 * loop[i] + 3; ++h)
      if (ctx.topo.twin[h] / 3 == loop[(i + 1) % loop.size()])
        crossed.push_back(h), crossed.push_back(ctx.topo.twin[h]);
  std::sort(crossed.begin(), crossed.end());
  std::vector<int> verts;
  for (int f : ball)
    for (int k = 0; k < 3; ++k) verts.push_back((*ctx.F)(f, k));
  std::sort(verts.begin(), verts.end());
  verts.erase(std::unique(verts.begin(), verts.end()), verts.end());
  const auto local = [&](int v) { return int(std::lower_bound(verts.begin(), verts.end(), v) - verts.begin()); };
  std::vector<int> root(verts.size());
  std::iota(root.begin(), root.end(), 0);
  const auto find = [&](int v) {
    while (root[v] != v) v = root[v] = root[root[v]];
    return v;
  };
  for (int f : ball)
    for (int h = 3 * f; h < 3 * f + 3; ++h)
      if (!std::binary_search(crossed.begin(), crossed.end(), h))
        root[find(local(ctx.topo.from(h)))] = find(local(ctx.topo.to(h)));
  for (size_t v = 0; v < verts.size(); ++v)
    if (find(int(v)) != find(0)) return true;
  return false;
}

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

// The shortest non-contractible dual loop of the ball that `cuts` accepts: from each of its
// faces a breadth-first tree, closed by each non-tree edge in order of length (Erickson and
// Har-Peled's search for a shortest non-separating cycle). Empty if the ball has none.
template <class Cuts>
FaceLoop shortest_loop(const Context& ctx, const std::vector<int>& ball, const Cuts& cuts) {
  const int nf = ctx.num_faces();
  std::vector<char> in_ball(nf, 0);
  for (int f : ball) in_ball[f] = 1;
  std::vector<int> parent(nf, -1), depth(nf, -1);
  FaceLoop best;
  for (int root : ball) {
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
      if (separates_ball(ctx, ball, loop) || !cuts(loop)) continue;
      best = std::move(loop);
      break;
    }
  }
  return best;
}

}  // namespace

FilledMesh fill_small_handles(const RowMatrixX3d& V, const RowMatrixX3i& F,
                              const FillHandlesOptions& options) {
  FilledMesh out;
  out.V = V, out.F = F;
  out.old_vertex = Eigen::VectorXi::LinSpaced(V.rows(), 0, int(V.rows()) - 1);
  out.report = proposal::check_closed_mesh(V, F);
  if (!out.report.ok()) return out;
  const Context ctx = proposal::make_context(V, F, Eigen::Matrix3d::Identity(), RowMatrixX2i(0, 2), 0.2);
  std::vector<Eigen::Vector3d> caps_v;
  std::vector<Eigen::Vector3i> caps_f;
  std::vector<char> gone(F.rows(), 0);
  for (const std::vector<int>& ball : proposal::small_handles(ctx, options.max_area)) {
    const FaceLoop loop = shortest_loop(ctx, ball, [&](const FaceLoop& l) { return !strip_sides(ctx, gone, l).empty(); });
    if (!loop.empty()) cut_and_cap(ctx, loop, caps_v, caps_f, gone), ++out.filled;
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

}  // namespace polycube
