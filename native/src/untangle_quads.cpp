// untangle_quads: where the pulled-back quads fold, vertices move on the input to raise the
// worst quad, first one at a time (max-min rounds, sweeps), then a group of folds at once in a
// plane (the foldover-free barrier on the quads' corner triangles).
#include "polycube/quad_mesh.h"

#include "polycube/layout_graph.h"

#include "detail/mesh_topology.h"
#include "detail/quad_corners.h"
#include "detail/triangle_bvh.h"
#include "detail/untangle.h"
#include "detail/vertex_smoother.h"

#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <numeric>
#include <tuple>
#include <unordered_map>

namespace polycube {

namespace {

using detail::corners_of;
using detail::quad_triangles;
using detail::shortest_edge;
using detail::surface_jacobian;

// Per quad of the mesh, the shortest its edges may become: detail::kMinEdgeShare of the shortest
// now, when the untangling begins (after any crease snapping), and not per pass, which would
// compound (cow at 4,000 quads without it: 24 quads with an edge under 1 % of the median one,
// elk 21, couplingdown 43).
std::vector<double> edge_floors(const QuadMesh& mesh) {
  std::vector<double> floor(mesh.Q.rows());
  for (int q = 0; q < mesh.Q.rows(); ++q) floor[q] = detail::kMinEdgeShare * shortest_edge(mesh.V, mesh.Q, q);
  return floor;
}

std::vector<int> distinct(std::vector<int> ids) {
  std::sort(ids.begin(), ids.end());
  ids.erase(std::unique(ids.begin(), ids.end()), ids.end());
  return ids;
}

// The quads' scaled Jacobians as the pass measures them, and how close to the input they must
// stay. Each corner is judged twice: against the quad's centre normal (Verdict's) and against
// the input's normal under it (on the quad's patch): a quad folded over a sharp edge of the
// input, or turned over, is negative in the second although Verdict's measure, which sees the
// quad alone, is not. Both count as corners, and no move turns either non-positive.
// A move that takes the quads farther from the input is refused: a sample of theirs (edge
// midpoints, centres) beyond the farthest one before the pass, or an input vertex near them
// beyond that or beyond its own distance before, whichever is larger. Sliding vertices would
// otherwise cut across creases and uncover tips. So is a move that takes a quad's shortest edge
// under its floor.
class SurfaceJacobians : public detail::ElementQuality {
 public:
  // Q #E by 4 the measured quads, patch #E their faces, floor #E their edges' least length;
  // input the polycube mesh whose V_mesh, F and face_patch the surface projector holds.
  SurfaceJacobians(const RowMatrixX3d& V, const RowMatrixX4i& Q, const std::vector<int>& patch,
                   std::vector<double> floor, const detail::SurfaceProjector& surface,
                   const Parameterization& input)
      : V_(V), Q_(Q), patch_(patch), floor_(std::move(floor)), surface_(surface),
        normals_(V, Q, patch, surface), owned_(Q.rows()) {
    std::vector<double> gap(Q.rows(), 0);
    tbb::parallel_for(0, int(Q.rows()), [&](int q) {
      normals_.look_up(q);
      for (int k = 0; k < 4; ++k) gap[q] = std::max(gap[q], this->gap(q, k));
    });
    Eigen::AlignedBox3d box;
    double edge = 0;
    for (int q = 0; q < Q.rows(); ++q)
      for (int k = 0; k < 4; ++k)
        box.extend(normals_.at(q, k)), edge = std::max(edge, (normals_.at(q, (k + 1) % 4) - normals_.at(q, k)).norm());
    // Plus rounding, for the quads on a plane.
    bound_ = *std::max_element(gap.begin(), gap.end()) + 1e-9 * box.diagonal().norm();
    own_input_vertices(input, box, edge);
  }

  void corners(int q, std::vector<double>& out) const override {
    normals_.corners(q, out);
  }

  bool fits(int v, const std::vector<int>& quads) const override {
    for (int q : quads) {
      if (shortest_edge(V_, Q_, q) < floor_[q]) return false;
      for (int k = 0; k < 4; ++k)
        if (Q_(q, k) == v && gap(q, k) > bound_) return false;
      for (const auto& [i, limit] : owned_[q])
        if (nearest(q, points_[i]) > limit) return false;
    }
    return true;
  }

  void moved(int v, const std::vector<int>& quads) override {
    for (int q : quads) normals_.moved(q, v);
  }

 private:
  // The input's vertices on the quads' patches and within the longest quad edge of them, each
  // owned by its nearest quad with the limit on its distance to that quad's ring.
  void own_input_vertices(const Parameterization& input, Eigen::AlignedBox3d box, double edge) {
    std::vector<char> on(input.face_patch.maxCoeff() + 1, 0), taken(input.V_mesh.rows(), 0);
    for (int p : patch_) on[p] = 1;
    box.extend(box.min() - Eigen::Vector3d::Constant(edge));
    box.extend(box.max() + Eigen::Vector3d::Constant(edge));
    for (int t = 0; t < input.F.rows(); ++t)
      if (on[input.face_patch[t]])
        for (int i = 0; i < 3; ++i) {
          const int u = input.F(t, i);
          const Eigen::Vector3d p = input.V_mesh.row(u).transpose();
          if (!taken[u] && box.contains(p)) taken[u] = 1, points_.push_back(p);
        }
    const RowMatrixX3i T = quad_triangles(Q_);  // the tree references it
    const detail::TriangleBvh quads(V_, T);
    std::unordered_map<int, std::vector<int>> at;  // vertex -> its measured quads
    for (int q = 0; q < Q_.rows(); ++q)
      for (int k = 0; k < 4; ++k) at[Q_(q, k)].push_back(q);
    ring_.resize(Q_.rows());
    for (int q = 0; q < Q_.rows(); ++q) {
      std::vector<int> ring;
      for (int k = 0; k < 4; ++k) ring.insert(ring.end(), at[Q_(q, k)].begin(), at[Q_(q, k)].end());
      ring_[q] = distinct(std::move(ring));
    }
    for (int i = 0; i < int(points_.size()); ++i) {
      const detail::ClosestPoint c = quads.closest(points_[i]);
      const double d = std::sqrt(c.squared_distance);
      if (d < edge) owned_[c.triangle / 2].emplace_back(i, std::max(bound_, d));
    }
  }

  // The farthest from the input of the midpoints of the two edges at corner k of quad q and of
  // its centre.
  double gap(int q, int k) const {
    Eigen::Vector3d x[4];
    corners_of(V_, Q_, q, x);
    const int patch = patch_[q];
    return std::max({surface_.distance(patch, (x[0] + x[1] + x[2] + x[3]) / 4),
                     surface_.distance(patch, (x[(k + 3) % 4] + x[k]) / 2),
                     surface_.distance(patch, (x[k] + x[(k + 1) % 4]) / 2)});
  }

  // The distance from p to the quads sharing a vertex with q (q too), split into triangles as
  // quad_quality does: moves hand input points on to the neighbours.
  double nearest(int q, const Eigen::Vector3d& p) const {
    double d = std::numeric_limits<double>::infinity();
    for (int r : ring_[q]) {
      Eigen::Vector3d x[4];
      corners_of(V_, Q_, r, x);
      for (int t : {1, 2}) {
        const Eigen::Vector3d w = detail::closest_barycentric(p, x[0], x[t], x[t + 1]);
        d = std::min(d, (w[0] * x[0] + w[1] * x[t] + w[2] * x[t + 1] - p).norm());
      }
    }
    return d;
  }

  const RowMatrixX3d& V_;
  const RowMatrixX4i& Q_;
  const std::vector<int>& patch_;
  const std::vector<double> floor_;
  const detail::SurfaceProjector& surface_;
  detail::QuadCornerNormals normals_;          // the input's normal under each quad corner
  double bound_ = 0;                           // the farthest quad sample before the pass
  std::vector<Eigen::Vector3d> points_;        // input vertices about the quads
  std::vector<std::vector<std::pair<int, double>>> owned_;  // per quad: its points, their limits
  std::vector<std::vector<int>> ring_;                      // per quad: those sharing a vertex
};

// A set of quads that grows by rings: the quads sharing a vertex with one of it.
struct QuadRegion {
  const RowMatrixX4i& Q;
  std::vector<int> quads;
  std::vector<char> in, touched;  // per quad, per vertex

  QuadRegion(const RowMatrixX4i& Q, int vertices) : Q(Q), in(Q.rows(), 0), touched(vertices, 0) {}
  void add(int q) {
    if (!in[q]) in[q] = 1, quads.push_back(q);
  }
  void add_ring() {
    for (int q : quads)
      for (int k = 0; k < 4; ++k) touched[Q(q, k)] = 1;
    for (int q = 0; q < Q.rows(); ++q)
      if (touched[Q(q, 0)] || touched[Q(q, 1)] || touched[Q(q, 2)] || touched[Q(q, 3)]) add(q);
  }
};

// The arc vertices (on: per vertex its patches) that share a quad edge with a corner of one of
// the `seeds`.
std::vector<char> next_to_corners(const QuadMesh& mesh, const std::vector<std::vector<int>>& on,
                                  const std::vector<int>& seeds) {
  std::vector<char> node(mesh.V.rows(), 0), corner(mesh.V.rows(), 0);
  for (int n = 0; n < mesh.node_vertex.size(); ++n) node[mesh.node_vertex[n]] = 1;
  for (int q : seeds)
    for (int k = 0; k < 4; ++k) corner[mesh.Q(q, k)] = node[mesh.Q(q, k)];
  return detail::arc_vertices_next_to(mesh.Q, on, corner);
}

}  // namespace

namespace {

// The least Jacobian of a quad's corners, each against the input's normal under it: the measure
// of SurfaceJacobians.
double surface_jacobian(const QuadMesh& mesh, int q, const detail::SurfaceProjector& surface) {
  Eigen::Vector3d x[4], n[4];
  corners_of(mesh.V, mesh.Q, q, x);
  for (int k = 0; k < 4; ++k) n[k] = surface.normal_under(mesh.Q(q, k), mesh.face_patch[q], detail::inside_corner(x, k));
  return surface_jacobian(x, n);
}

// The quads of `mesh` whose surface Jacobian is under `bound`; `min` (if given) receives the
// smallest of all.
std::vector<int> quads_under(const QuadMesh& mesh, const detail::SurfaceProjector& surface, double bound,
                             double* min = nullptr) {
  std::vector<double> j(mesh.Q.rows());
  tbb::parallel_for(0, int(mesh.Q.rows()), [&](int q) { j[q] = surface_jacobian(mesh, q, surface); });
  std::vector<int> out;
  for (int q = 0; q < mesh.Q.rows(); ++q)
    if (j[q] < bound) out.push_back(q);
  if (min) *min = j.empty() ? 1 : *std::min_element(j.begin(), j.end());
  return out;
}

// Per patch, the sharp edges of the input inside it (no arc follows them): the mesh edges whose
// two triangles lie on the patch with normals more than `angle` degrees apart.
std::vector<std::vector<std::pair<int, int>>> inner_creases(const Parameterization& param, double angle) {
  const detail::MeshTopology topo = detail::build_topology(param.F, int(param.V_mesh.rows()));
  const RowMatrixX3d normal = triangle_area_vectors(param.V_mesh, param.F).rowwise().normalized();
  const double cos_max = std::cos(angle * M_PI / 180);
  std::vector<std::vector<std::pair<int, int>>> creases(param.face_patch.size() ? param.face_patch.maxCoeff() + 1 : 0);
  for (int h = 0; h < 3 * int(param.F.rows()); ++h) {
    const int g = topo.twin[h], t = h / 3;
    if (g > h && param.face_patch[t] == param.face_patch[g / 3] && normal.row(t).dot(normal.row(g / 3)) < cos_max)
      creases[param.face_patch[t]].emplace_back(topo.from(h), topo.to(h));
  }
  return creases;
}

// Where a quad edge inside a face crosses a crease of the input there (the input's normals under
// its two ends more than crease_angle apart), its end nearer the crease goes onto it: per
// vertex, the mean of the points its crossing edges give. Vertices on arcs and corners stay (a
// crease's end on an arc leaves the quad there across it). on: per vertex its patches.
std::map<int, Eigen::RowVector3d> crease_targets(const QuadMesh& mesh, const Parameterization& param,
                                                 const detail::SurfaceProjector& surface,
                                                 const std::vector<std::vector<int>>& on, double crease_angle) {
  const auto creases = inner_creases(param, crease_angle);
  // The closest point of v's patch's creases, and its distance.
  const auto closest = [&](int v) {
    std::pair<Eigen::RowVector3d, double> best{mesh.V.row(v), std::numeric_limits<double>::infinity()};
    for (const auto& [i, j] : creases[on[v][0]]) {
      const Eigen::RowVector3d a = param.V_mesh.row(i), d = param.V_mesh.row(j) - a;
      const Eigen::RowVector3d c = a + std::clamp((mesh.V.row(v) - a).dot(d) / d.squaredNorm(), 0.0, 1.0) * d;
      if ((c - mesh.V.row(v)).norm() < best.second) best = {c, (c - mesh.V.row(v)).norm()};
    }
    return best;
  };
  const double cos_max = std::cos(crease_angle * M_PI / 180);
  std::map<int, std::pair<Eigen::RowVector3d, int>> sum;  // vertex -> (sum, count)
  for (int q = 0; q < mesh.Q.rows(); ++q) {
    const int p = mesh.face_patch[q];
    for (int k = 0; k < 4 && !creases[p].empty(); ++k) {
      const int a = mesh.Q(q, k), b = mesh.Q(q, (k + 1) % 4);
      if (on[a] != std::vector<int>{p} || on[b] != std::vector<int>{p} ||
          surface.normal(p, mesh.V.row(a).transpose()).dot(surface.normal(p, mesh.V.row(b).transpose())) >= cos_max)
        continue;
      const auto ca = closest(a), cb = closest(b);
      const auto& [v, c] = ca.second <= cb.second ? std::make_pair(a, ca) : std::make_pair(b, cb);
      if (c.second > 0 && c.second < (mesh.V.row(a) - mesh.V.row(b)).norm()) {
        auto& [at, count] = sum.emplace(v, std::make_pair(Eigen::RowVector3d::Zero().eval(), 0)).first->second;
        at += c.first, ++count;
      }
    }
  }
  std::map<int, Eigen::RowVector3d> target;
  for (const auto& [v, s] : sum) target.emplace(v, s.first / s.second);
  return target;
}

// How far under its own worst (or under `keep`) a vertex's worst quad may fall in
// snap_to_creases: the first and last vertices of a row lower the quads between them and the
// crease's ends a little, and sending them back would send the whole row back, one vertex after
// the other (fandisk). The max-min passes after lift those quads again.
constexpr double kSnapSlack = 0.02;

// Quad vertices onto the creases of the input that no arc follows (crease_targets): a row of
// quads that straddled one then has its edges along it. A vertex goes back where its worst quad
// (surface Jacobian) ends under the lesser of `keep` and the worst of all the moved vertices'
// quads before, or more than kSnapSlack under the lesser of `keep` and its own worst before,
// until none does: the minimum never drops (but for one above `keep`, which stays above it), and
// no quad falls more than the slack under `keep` or under what it was.
// on: per vertex its patches.
void snap_to_creases(QuadMesh& mesh, const Parameterization& param, const detail::SurfaceProjector& surface,
                     const std::vector<std::vector<int>>& on, double crease_angle, double keep) {
  const auto target = crease_targets(mesh, param, surface, on, crease_angle);
  if (target.empty()) return;
  std::vector<std::vector<int>> quads_of(mesh.V.rows());
  for (int q = 0; q < mesh.Q.rows(); ++q)
    for (int k = 0; k < 4; ++k) quads_of[mesh.Q(q, k)].push_back(q);
  const auto worst = [&](int v) {
    double w = std::numeric_limits<double>::infinity();
    for (int q : quads_of[v]) w = std::min(w, surface_jacobian(mesh, q, surface));
    return w;
  };
  std::vector<std::tuple<int, Eigen::RowVector3d, double>> moved;  // vertex, old position, least allowed
  double floor = std::numeric_limits<double>::infinity();
  for (const auto& [v, at] : target) {
    const double before = worst(v);
    moved.emplace_back(v, mesh.V.row(v), std::min(before, keep) - kSnapSlack);
    floor = std::min(floor, before);
  }
  for (const auto& [v, at] : target) mesh.V.row(v) = at;
  for (bool back = true; back;) {
    back = false;
    for (auto& [v, old, least] : moved)
      if (v >= 0 && worst(v) < std::max(least, std::min(floor, keep))) mesh.V.row(v) = old, v = -1, back = true;
  }
}

// The max-min rounds and the sweeps of untangle_quads around the `seeds`. The region around them
// moves; the ring beyond is measured too (it holds the other corners of the region's vertices).
void raise_around(QuadMesh& mesh, const Parameterization& param, const QuadUntangleOptions& options,
                  const std::vector<double>& floor, const std::vector<int>& seeds) {
  if (seeds.empty()) return;
  QuadRegion region(mesh.Q, int(mesh.V.rows()));
  for (int q : seeds) region.add(q);
  for (int ring = 0; ring < options.rings; ++ring) region.add_ring();
  const int moving = int(region.quads.size());
  region.add_ring();

  RowMatrixX4i Q(region.quads.size(), 4);  // the measured quads, the moving ones first
  std::vector<int> patch(region.quads.size());
  std::vector<double> least(region.quads.size());
  for (size_t e = 0; e < region.quads.size(); ++e) {
    Q.row(e) = mesh.Q.row(region.quads[e]);
    patch[e] = mesh.face_patch[region.quads[e]];
    least[e] = floor[region.quads[e]];
  }
  // Their patches hold every patch and arc of the moving vertices.
  std::vector<std::vector<int>> on = detail::vertex_patches(int(mesh.V.rows()), mesh.Q, mesh.face_patch, mesh.node_vertex);
  const detail::SurfaceProjector surface(param.V_mesh, param.F, param.face_patch, on, distinct(patch),
                                         options.leave_arcs ? next_to_corners(mesh, on, seeds) : std::vector<char>{});
  SurfaceJacobians quality(mesh.V, Q, patch, std::move(least), surface, param);
  detail::VertexSmoother s(mesh.V, detail::RowMatrixXi(Q), {{0, 1}, {1, 2}, {2, 3}, {3, 0}}, quality,
                           {int(mesh.V.rows()), &surface});
  s.heartbeat = options.heartbeat;
  std::vector<int> own(moving);
  std::iota(own.begin(), own.end(), 0);
  s.raise_worst(own, options.below, options.rounds);
  s.sweeps(distinct(std::vector<int>(Q.data(), Q.data() + 4 * moving)), options.sweeps);
}

// The quads of `quads` that share a vertex, grouped: one list per connected group.
std::vector<std::vector<int>> components(const RowMatrixX4i& Q, int vertices, const std::vector<int>& quads) {
  std::vector<std::vector<int>> at(vertices);
  for (int q : quads)
    for (int k = 0; k < 4; ++k) at[Q(q, k)].push_back(q);
  std::unordered_map<int, char> seen;
  std::vector<std::vector<int>> out;
  for (int q0 : quads) {
    if (!seen.emplace(q0, 1).second) continue;
    std::vector<int> group{q0};
    for (size_t i = 0; i < group.size(); ++i)
      for (int k = 0; k < 4; ++k)
        for (int r : at[Q(group[i], k)])
          if (seen.emplace(r, 1).second) group.push_back(r);
    out.push_back(std::move(group));
  }
  return out;
}

// Folded quads among `quads` (surface Jacobian <= 0), and the worst surface Jacobian.
struct Folds {
  int folded = 0;
  double worst = 1;
  bool better_than(const Folds& o) const { return folded < o.folded || (folded == o.folded && worst > o.worst); }
};

Folds folds(const QuadMesh& mesh, const std::vector<int>& quads, const detail::SurfaceProjector& surface) {
  Folds out;
  for (int q : quads) {
    const double j = surface_jacobian(mesh, q, surface);
    out.folded += j <= 0, out.worst = std::min(out.worst, j);
  }
  return out;
}

// The corner triangles (k - 1, k, k + 1) of `quads` in local vertex ids, and their reference:
// right-angled, legs `edge` long, the shape of a square's corner.
std::pair<RowMatrixX3i, detail::ReferenceTriangles> corner_triangles(const RowMatrixX4i& Q, const std::vector<int>& quads,
                                                                     const std::unordered_map<int, int>& local,
                                                                     double edge) {
  RowMatrixX3i F(4 * quads.size(), 3), own(F.rows(), 3);
  RowMatrixX3d P(3 * F.rows(), 3);
  for (size_t e = 0; e < quads.size(); ++e)
    for (int k = 0; k < 4; ++k) {
      const int t = int(4 * e + k);
      for (int i = 0; i < 3; ++i) F(t, i) = local.at(Q(quads[e], (k + 3 + i) % 4));
      own.row(t) << 3 * t, 3 * t + 1, 3 * t + 2;
      P.row(3 * t) << 0, edge, 0;
      P.row(3 * t + 1).setZero();
      P.row(3 * t + 2) << edge, 0, 0;
    }
  return {F, detail::reference_triangles(own, P, 1.0)};
}

// One group of quads around folds, untangled at once in the plane of its input normals' mean:
// laid on the plane, the corner triangles untangled there (Garanzha et al.'s barrier, every
// vertex free but those on arcs, corners and the group's border), lifted back onto the patches
// from the height each vertex had. Kept where fewer quads fold (or as many, less deeply) and no
// quad's shortest edge falls under its floor.
// A group whose normals spread too far for one plane (their mean under half a unit) stays.
void untangle_group_in_plane(QuadMesh& mesh, const std::vector<int>& quads, const std::vector<char>& held,
                             const std::vector<double>& floor, const detail::SurfaceProjector& surface,
                             const UntangleOptions& untangle) {
  std::unordered_map<int, int> local;
  std::vector<int> global;  // vertex per local id
  Eigen::Vector3d normal = Eigen::Vector3d::Zero(), origin = Eigen::Vector3d::Zero();
  double edge = 0;
  for (int q : quads) {
    Eigen::Vector3d x[4];
    corners_of(mesh.V, mesh.Q, q, x);
    normal += surface.normal(mesh.face_patch[q], (x[0] + x[1] + x[2] + x[3]) / 4);
    for (int k = 0; k < 4; ++k) {
      edge += (x[(k + 1) % 4] - x[k]).norm() / double(4 * quads.size());
      if (local.emplace(mesh.Q(q, k), int(global.size())).second) global.push_back(mesh.Q(q, k)), origin += x[k];
    }
  }
  if (normal.norm() < 0.5 * double(quads.size())) return;
  normal.normalize(), origin /= double(global.size());
  const Eigen::Vector3d t1 = normal.unitOrthogonal(), t2 = normal.cross(t1);  // (t1, t2, normal) right-handed
  const int n = int(global.size());
  detail::RowMatrixX2d X(n, 2);
  RowMatrixX3d before(n, 3);
  std::vector<char> fixed(n);
  for (int i = 0; i < n; ++i) {
    before.row(i) = mesh.V.row(global[i]);
    const Eigen::Vector3d d = before.row(i).transpose() - origin;
    X.row(i) << d.dot(t1), d.dot(t2);
    fixed[i] = held[global[i]];
  }
  const auto [F, reference] = corner_triangles(mesh.Q, quads, local, edge);
  const Folds was = folds(mesh, quads, surface);
  detail::untangle(F, reference, fixed, 0.0, untangle, X);
  for (int i = 0; i < n; ++i)
    if (!fixed[i]) {
      const double height = (before.row(i).transpose() - origin).dot(normal);
      const Eigen::Vector3d x = origin + X(i, 0) * t1 + X(i, 1) * t2 + height * normal;
      mesh.V.row(global[i]) = surface.project(global[i], x.transpose());
    }
  const bool collapsed = std::any_of(quads.begin(), quads.end(),
                                     [&](int q) { return shortest_edge(mesh.V, mesh.Q, q) < floor[q]; });
  if (collapsed || !folds(mesh, quads, surface).better_than(was))
    for (int i = 0; i < n; ++i) mesh.V.row(global[i]) = before.row(i);
}

// The seeds and options.plane_rings rings of quads around them, group by group in a plane.
void untangle_in_plane(QuadMesh& mesh, const Parameterization& param, const QuadUntangleOptions& options,
                       const std::vector<double>& floor, const std::vector<int>& seeds) {
  QuadRegion region(mesh.Q, int(mesh.V.rows()));
  for (int q : seeds) region.add(q);
  for (int ring = 0; ring < options.plane_rings; ++ring) region.add_ring();
  const std::vector<std::vector<int>> on =
      detail::vertex_patches(int(mesh.V.rows()), mesh.Q, mesh.face_patch, mesh.node_vertex);
  std::vector<int> patch;
  for (int q : region.quads) patch.push_back(mesh.face_patch[q]);
  const detail::SurfaceProjector surface(param.V_mesh, param.F, param.face_patch, on, distinct(patch));
  std::vector<char> held(mesh.V.rows(), 0);  // on an arc or a corner, or on a quad outside
  for (int v = 0; v < mesh.V.rows(); ++v) held[v] = on[v].size() != 1 || !surface.movable(v);
  for (int q = 0; q < mesh.Q.rows(); ++q)
    if (!region.in[q])
      for (int k = 0; k < 4; ++k) held[mesh.Q(q, k)] = 1;
  UntangleOptions untangle;
  untangle.heartbeat = options.heartbeat;
  for (const std::vector<int>& group : components(mesh.Q, int(mesh.V.rows()), region.quads))
    untangle_group_in_plane(mesh, group, held, floor, surface, untangle);
}

// Max-min passes, each around the quads under `below` after the last, while one raises the
// minimum (a pass leaves quads it pushed under `below` next to its region unseeded).
void raise_passes(QuadMesh& mesh, const Parameterization& param, const QuadUntangleOptions& options,
                  const std::vector<double>& floor, const detail::SurfaceProjector& surface) {
  double before = 0, after = 0;
  std::vector<int> seeds = quads_under(mesh, surface, options.below, &before);
  for (int pass = 0; pass < options.passes && !seeds.empty(); ++pass, before = after) {
    raise_around(mesh, param, options, floor, seeds);
    seeds = quads_under(mesh, surface, options.below, &after);
    if (!(after > before)) break;
  }
}

}  // namespace

void untangle_quads(QuadMesh& mesh, const Parameterization& param, const QuadUntangleOptions& options) {
  const std::vector<std::vector<int>> on =
      detail::vertex_patches(int(mesh.V.rows()), mesh.Q, mesh.face_patch, mesh.node_vertex);
  const detail::SurfaceProjector surface(param.V_mesh, param.F, param.face_patch, on);
  if (options.crease_angle > 0) snap_to_creases(mesh, param, surface, on, options.crease_angle, options.below);
  const std::vector<double> floor = edge_floors(mesh);
  raise_passes(mesh, param, options, floor, surface);
  // Folded: a corner <= 0 by Verdict's measure or against the input's normal under it (quad_quality
  // counts Verdict's alone).
  const std::vector<int> folded = quads_under(mesh, surface, std::numeric_limits<double>::denorm_min());
  if (options.plane_rings == 0 || folded.empty()) return;
  untangle_in_plane(mesh, param, options, floor, folded);
  raise_passes(mesh, param, options, floor, surface);
}

}  // namespace polycube
