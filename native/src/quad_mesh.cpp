#include "polycube/quad_mesh.h"

#include "detail/quad_corners.h"
#include "detail/require.h"
#include "detail/stage_timer.h"
#include "detail/triangle_bvh.h"
#include "detail/untangle.h"
#include "detail/vertex_smoother.h"

#include <opensubdiv/far/primvarRefiner.h>
#include <opensubdiv/far/topologyDescriptor.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <memory>
#include <numeric>
#include <unordered_map>

namespace polycube {

namespace {

using namespace OpenSubdiv;

// ============================================================================================
// Coarse layout: unit cells of each face, grid points shared across the polycube's edges
// ============================================================================================

struct GridKey {
  std::size_t operator()(const Eigen::Vector3i& p) const {
    return std::size_t(p.x()) * 73856093u ^ std::size_t(p.y()) * 19349663u ^ std::size_t(p.z()) * 83492791u;
  }
};

// Cells (i, j) of a rectilinear face with holes, by scanlines through the cell centres: the
// even-odd rule over all loops is right because holes nest properly in a valid polycube.
std::vector<Eigen::Vector2i> face_cells(const std::vector<std::vector<Eigen::Vector2i>>& loops) {
  int lo = std::numeric_limits<int>::max(), hi = std::numeric_limits<int>::min();
  for (const auto& loop : loops)
    for (const Eigen::Vector2i& p : loop) lo = std::min(lo, p.y()), hi = std::max(hi, p.y());
  std::vector<Eigen::Vector2i> cells;
  std::vector<int> crossings;
  for (int j = lo; j < hi; ++j) {
    crossings.clear();
    for (const auto& loop : loops)
      for (size_t k = 0; k < loop.size(); ++k) {
        const Eigen::Vector2i a = loop[k], b = loop[(k + 1) % loop.size()];
        if (a.x() == b.x() && std::min(a.y(), b.y()) <= j && j < std::max(a.y(), b.y()))
          crossings.push_back(a.x());
      }
    std::sort(crossings.begin(), crossings.end());
    POLYCUBE_REQUIRE(crossings.size() % 2 == 0, "face loop is not closed on the grid");
    for (size_t k = 0; k < crossings.size(); k += 2)
      for (int i = crossings[k]; i < crossings[k + 1]; ++i) cells.emplace_back(i, j);
  }
  return cells;
}

}  // namespace

QuadLayout quad_layout(const IntegerPolycube& cube) {
  std::unordered_map<Eigen::Vector3i, int, GridKey> id;
  std::vector<Eigen::Vector3i> points;
  auto vertex = [&](const Eigen::Vector3i& p) {
    const auto [it, fresh] = id.emplace(p, int(points.size()));
    if (fresh) points.push_back(p);
    return it->second;
  };
  std::vector<Eigen::Vector4i> quads;
  std::vector<int> patch;
  for (const PolycubeFace& f : cube.polycube.faces) {
    const int a = f.axis, u = (a + 1) % 3, v = (a + 2) % 3;
    const int level = cube.nodes(f.loops[0][0], a);
    std::vector<std::vector<Eigen::Vector2i>> loops;
    for (const auto& loop : f.loops) {
      loops.emplace_back();
      for (int n : loop) loops.back().emplace_back(cube.nodes(n, u), cube.nodes(n, v));
    }
    for (const Eigen::Vector2i& c : face_cells(loops)) {
      Eigen::Vector4i q;
      const int du[4] = {0, 1, 1, 0}, dv[4] = {0, 0, 1, 1};
      for (int k = 0; k < 4; ++k) {
        Eigen::Vector3i p;
        p[a] = level, p[u] = c.x() + du[k], p[v] = c.y() + dv[k];
        q[k] = vertex(p);
      }
      // (u, v, a) is right-handed, so this order faces +e_a; mirrored faces reverse it.
      if (f.sign < 0) std::swap(q[1], q[3]);
      quads.push_back(q);
      patch.push_back(f.patch);
    }
  }
  QuadLayout out;
  out.V.resize(points.size(), 3);
  for (size_t i = 0; i < points.size(); ++i) out.V.row(i) = cube.size * points[i].cast<double>().transpose();
  out.Q.resize(quads.size(), 4);
  for (size_t q = 0; q < quads.size(); ++q) out.Q.row(q) = quads[q].transpose();
  out.face_patch = Eigen::Map<const Eigen::VectorXi>(patch.data(), Eigen::Index(patch.size()));
  out.node_vertex.resize(cube.nodes.rows());
  for (int n = 0; n < cube.nodes.rows(); ++n) {
    const auto it = id.find(cube.nodes.row(n).transpose());
    POLYCUBE_REQUIRE(it != id.end(), "a polycube corner is no grid point of its faces");
    out.node_vertex[n] = it->second;
  }
  return out;
}

// ============================================================================================
// OpenSubdiv refinement
// ============================================================================================

namespace {

struct Point {
  Eigen::Vector3d p = Eigen::Vector3d::Zero();
  void Clear(void* = nullptr) { p.setZero(); }
  void AddWithWeight(const Point& src, double w) { p += w * src.p; }
};

// Quad edges between two faces of the polycube: the creases that keep Catmull-Clark's points
// on their planes (three of them at a corner make it a corner).
std::vector<int> crease_pairs(const QuadLayout& coarse) {
  std::unordered_map<long long, int> first;  // edge key -> patch of the first quad seen
  std::vector<int> pairs;
  const long long n = coarse.V.rows();
  for (int q = 0; q < coarse.Q.rows(); ++q)
    for (int k = 0; k < 4; ++k) {
      const int a = coarse.Q(q, k), b = coarse.Q(q, (k + 1) % 4);
      const long long key = std::min(a, b) * n + std::max(a, b);
      const auto [it, fresh] = first.emplace(key, coarse.face_patch[q]);
      if (!fresh && it->second != coarse.face_patch[q]) pairs.insert(pairs.end(), {a, b});
    }
  return pairs;
}

std::unique_ptr<Far::TopologyRefiner> make_refiner(const QuadLayout& coarse, const RefineOptions& options,
                                                   const std::vector<int>& creases,
                                                   const std::vector<float>& sharpness) {
  const std::vector<int> counts(coarse.Q.rows(), 4);
  Far::TopologyDescriptor desc;
  desc.numVertices = int(coarse.V.rows());
  desc.numFaces = int(coarse.Q.rows());
  desc.numVertsPerFace = counts.data();
  desc.vertIndicesPerFace = coarse.Q.data();  // row-major: four ids per face in a row
  desc.numCreases = int(sharpness.size());
  desc.creaseVertexIndexPairs = creases.data();
  desc.creaseWeights = sharpness.data();
  Sdc::Options sdc;
  sdc.SetVtxBoundaryInterpolation(Sdc::Options::VTX_BOUNDARY_EDGE_AND_CORNER);
  const Sdc::SchemeType type =
      options.scheme == RefineOptions::Scheme::Bilinear ? Sdc::SCHEME_BILINEAR : Sdc::SCHEME_CATMARK;
  using Factory = Far::TopologyRefinerFactory<Far::TopologyDescriptor>;
  std::unique_ptr<Far::TopologyRefiner> refiner(Factory::Create(desc, Factory::Options(type, sdc)));
  POLYCUBE_REQUIRE(refiner, "OpenSubdiv rejected the quad layout");
  refiner->RefineUniform(Far::TopologyRefiner::UniformOptions(options.level));
  return refiner;
}

}  // namespace

QuadLayout refine_layout(const QuadLayout& coarse, const IntegerPolycube& cube, const RefineOptions& options) {
  POLYCUBE_REQUIRE(options.level >= 0 && options.level <= 8, "refinement level must be in 0..8");
  if (options.level == 0) return coarse;
  const bool smooth = options.scheme == RefineOptions::Scheme::CatmullClark;
  const std::vector<int> creases = smooth ? crease_pairs(coarse) : std::vector<int>{};
  const std::vector<float> sharpness(creases.size() / 2, Sdc::Crease::SHARPNESS_INFINITE);
  const auto refiner = make_refiner(coarse, options, creases, sharpness);

  Far::PrimvarRefinerReal<double> primvar(*refiner);
  std::vector<Point> points(coarse.V.rows());
  for (int v = 0; v < coarse.V.rows(); ++v) points[v].p = coarse.V.row(v).transpose();
  std::vector<int> patch(coarse.face_patch.data(), coarse.face_patch.data() + coarse.face_patch.size());
  Eigen::VectorXi node_vertex = coarse.node_vertex;
  for (int level = 1; level <= options.level; ++level) {
    const Far::TopologyLevel& child = refiner->GetLevel(level);
    std::vector<Point> next(child.GetNumVertices());
    std::vector<int> next_patch(child.GetNumFaces());
    primvar.Interpolate(level, points, next);
    primvar.InterpolateFaceUniform(level, patch, next_patch);
    for (int n = 0; n < node_vertex.size(); ++n)
      node_vertex[n] = refiner->GetLevel(level - 1).GetVertexChildVertex(node_vertex[n]);
    points.swap(next);
    patch.swap(next_patch);
  }

  const Far::TopologyLevel& last = refiner->GetLevel(options.level);
  QuadLayout out;
  out.V.resize(points.size(), 3);
  for (size_t v = 0; v < points.size(); ++v) out.V.row(v) = points[v].p.transpose();
  out.Q.resize(last.GetNumFaces(), 4);
  for (int f = 0; f < last.GetNumFaces(); ++f) {
    const Far::ConstIndexArray fv = last.GetFaceVertices(f);
    POLYCUBE_REQUIRE(fv.size() == 4, "refinement of quads made a non-quad");
    for (int k = 0; k < 4; ++k) out.Q(f, k) = fv[k];
  }
  out.face_patch = Eigen::Map<const Eigen::VectorXi>(patch.data(), Eigen::Index(patch.size()));
  out.node_vertex = node_vertex;
  // Creases keep Catmull-Clark's points on their planes up to rounding; put them back exactly
  // (a vertex on a polycube edge lies on both faces' planes, a corner on three).
  if (smooth)
    for (int f = 0; f < out.Q.rows(); ++f) {
      const PolycubeFace& face = cube.polycube.faces[out.face_patch[f]];
      const double plane = cube.size * cube.offsets[face.patch];
      for (int k = 0; k < 4; ++k) out.V(out.Q(f, k), face.axis) = plane;
    }
  return out;
}

// ============================================================================================
// Pull-back
// ============================================================================================

// Factored out of quad_mesh() for hex_mesh(), which needs the same polycube mesh.
ParameterizationResult parameterize_on_grid(const Solution& solution, const IntegerPolycube& cube,
                                            const RowMatrixX3d& V, const RowMatrixX3i& F,
                                            const ParameterizationOptions& options) {
  Solution on_grid = solution;
  on_grid.embedding.offsets = cube.size * cube.offsets.cast<double>();
  on_grid.polycube = cube.polycube;
  on_grid.validity = cube.validity;
  return parameterize(on_grid, V, F, options);
}

namespace {

// The point x of a face (in-plane coordinates u, v, cells) carried onto the same face of another
// polycube by the mean value coordinates of the face's loops (Hormann & Floater 2006, signed
// angles, so holes count): linear along each edge of the face, the corners onto the corners.
// from, to: the loops' corners in both polycubes, loop after loop; sizes: corners per loop.
Eigen::Vector2d mean_value_map(const Eigen::Vector2d& x, const std::vector<Eigen::Vector2d>& from,
                               const std::vector<Eigen::Vector2d>& to, const std::vector<int>& sizes) {
  const auto cross = [](const Eigen::Vector2d& a, const Eigen::Vector2d& b) { return a.x() * b.y() - a.y() * b.x(); };
  // The edge (start i, end j) of each corner of each loop.
  std::vector<std::pair<int, int>> edges;
  for (int start = 0, l = 0; l < int(sizes.size()); start += sizes[l++])
    for (int k = 0; k < sizes[l]; ++k) edges.emplace_back(start + k, start + (k + 1) % sizes[l]);
  for (const auto& [i, j] : edges) {  // on the boundary: along the edge
    const Eigen::Vector2d si = from[i] - x, sj = from[j] - x;
    const double length = (from[j] - from[i]).norm();
    if (si.norm() <= 1e-12 * length) return to[i];
    if (std::abs(cross(si, sj)) <= 1e-12 * length * length && si.dot(sj) < 0)
      return to[i] + (si.norm() / length) * (to[j] - to[i]);
  }
  // tan(alpha_i / 2) of the signed angle at x from corner i to corner j; 0 when they line up.
  std::vector<double> half_tan(from.size());
  for (const auto& [i, j] : edges) {
    const Eigen::Vector2d si = from[i] - x, sj = from[j] - x;
    const double c = cross(si, sj);
    half_tan[i] = c == 0 ? 0 : (si.norm() * sj.norm() - si.dot(sj)) / c;
  }
  std::vector<int> previous(from.size());
  for (const auto& [i, j] : edges) previous[j] = i;
  Eigen::Vector2d sum = Eigen::Vector2d::Zero();
  double weight = 0;
  for (size_t i = 0; i < from.size(); ++i) {
    const double w = (half_tan[previous[i]] + half_tan[i]) / (from[i] - x).norm();
    sum += w * to[i], weight += w;
  }
  return sum / weight;
}

// The face of a quad holding each vertex of `layout`, #V (-1: none). A vertex on a polycube
// edge lies on both faces; either serves.
std::vector<int> vertex_faces(const QuadLayout& layout) {
  std::vector<int> face_of(layout.V.rows(), -1);
  for (int q = 0; q < layout.Q.rows(); ++q)
    for (int k = 0; k < 4; ++k) face_of[layout.Q(q, k)] = layout.face_patch[q];
  return face_of;
}

}  // namespace

RowMatrixX3d onto_polycube(const QuadLayout& layout, const IntegerPolycube& cube, const Polycube& target) {
  std::vector<std::vector<int>> vertices(cube.polycube.faces.size());
  const std::vector<int> face_of = vertex_faces(layout);
  for (int i = 0; i < int(face_of.size()); ++i)
    if (face_of[i] >= 0) vertices[face_of[i]].push_back(i);
  RowMatrixX3d out(layout.V.rows(), 3);
  tbb::parallel_for(0, int(cube.polycube.faces.size()), [&](int p) {
    const PolycubeFace& f = cube.polycube.faces[p];
    const int a = f.axis, u = (a + 1) % 3, v = (a + 2) % 3;
    std::vector<Eigen::Vector2d> from, to;
    std::vector<int> sizes;
    for (const auto& loop : f.loops) {
      sizes.push_back(int(loop.size()));
      for (int n : loop) {
        from.emplace_back(cube.nodes(n, u), cube.nodes(n, v));
        to.emplace_back(target.nodes(n, u), target.nodes(n, v));
      }
    }
    const double level = target.nodes(f.loops[0][0], a);
    for (int i : vertices[p]) {
      const Eigen::Vector2d x = mean_value_map(Eigen::Vector2d(layout.V(i, u), layout.V(i, v)) / cube.size, from, to, sizes);
      out(i, a) = level, out(i, u) = x.x(), out(i, v) = x.y();
    }
  });
  return out;
}

RowMatrixX3d pull_back(const QuadLayout& layout, const Parameterization& param) {
  const int np = param.face_patch.size() ? param.face_patch.maxCoeff() + 1 : 0;
  std::vector<std::vector<int>> triangles(np);
  for (int t = 0; t < param.F.rows(); ++t) triangles[param.face_patch[t]].push_back(t);
  std::vector<std::unique_ptr<detail::TriangleBvh>> bvh(np);
  tbb::parallel_for(0, np, [&](int p) {
    if (!triangles[p].empty())
      bvh[p] = std::make_unique<detail::TriangleBvh>(param.V, param.F, std::move(triangles[p]));
  });
  const std::vector<int> face_of = vertex_faces(layout);  // either face's triangles hold it
  RowMatrixX3d out(layout.V.rows(), 3);
  tbb::parallel_for(0, int(layout.V.rows()), [&](int v) {
    POLYCUBE_REQUIRE(face_of[v] >= 0 && face_of[v] < np && bvh[face_of[v]],
                     "a quad vertex has no parameterized face");
    const detail::ClosestPoint c = bvh[face_of[v]]->closest(layout.V.row(v).transpose());
    Eigen::RowVector3d x = Eigen::RowVector3d::Zero();
    for (int i = 0; i < 3; ++i) x += c.barycentric[i] * param.V_mesh.row(param.F(c.triangle, i));
    out.row(v) = x;
  });
  return out;
}

// ============================================================================================
// Quality
// ============================================================================================

namespace {

using detail::centre_normal;
using detail::corner_jacobian;
using detail::surface_jacobian;

double scaled_jacobian(const Eigen::Vector3d x[4]) {
  for (int k = 0; k < 4; ++k)
    if ((x[(k + 1) % 4] - x[k]).norm() <= std::numeric_limits<double>::min()) return 0;
  const Eigen::Vector3d centre = centre_normal(x);
  double worst = 1;
  for (int k = 0; k < 4; ++k) worst = std::min(worst, corner_jacobian(x, k, centre));
  return std::max(-1.0, worst);
}

void corners_of(const RowMatrixX3d& V, const RowMatrixX4i& Q, int q, Eigen::Vector3d x[4]) {
  for (int k = 0; k < 4; ++k) x[k] = V.row(Q(q, k)).transpose();
}

// Each quad q of Q as the triangles 2q (corners 0 1 2) and 2q + 1 (0 2 3).
RowMatrixX3i quad_triangles(const RowMatrixX4i& Q) {
  RowMatrixX3i T(2 * Q.rows(), 3);
  for (int q = 0; q < Q.rows(); ++q) {
    T.row(2 * q) << Q(q, 0), Q(q, 1), Q(q, 2);
    T.row(2 * q + 1) << Q(q, 0), Q(q, 2), Q(q, 3);
  }
  return T;
}

// Corners, edge midpoints and the centre of every polygon (rows of P, `sides` ids each).
template <class Faces>
std::vector<Eigen::Vector3d> samples(const RowMatrixX3d& V, const Faces& P) {
  const int sides = int(P.cols());
  std::vector<Eigen::Vector3d> out;
  out.reserve(P.rows() * (2 * sides + 1));
  for (int f = 0; f < P.rows(); ++f) {
    Eigen::Vector3d centre = Eigen::Vector3d::Zero();
    for (int k = 0; k < sides; ++k) {
      const Eigen::Vector3d a = V.row(P(f, k)), b = V.row(P(f, (k + 1) % sides));
      out.push_back(a);
      out.push_back(0.5 * (a + b));
      centre += a / sides;
    }
    out.push_back(centre);
  }
  return out;
}

double farthest(const std::vector<Eigen::Vector3d>& points, const detail::TriangleBvh& bvh) {
  std::vector<double> d(points.size());
  tbb::parallel_for(std::size_t(0), points.size(), [&](std::size_t i) { d[i] = bvh.closest(points[i]).squared_distance; });
  return d.empty() ? 0 : std::sqrt(*std::max_element(d.begin(), d.end()));
}

// Quads whose centre normal points against the reference's: the mean of the unit normals of the
// reference triangles closest to the quad's corners and centre. One sample alone, the centre's,
// may lie across a sharp crease (at right angles to the quad) when the quad cuts the crease.
int turned_over(const RowMatrixX3d& V, const RowMatrixX4i& Q, const RowMatrixX3d& V_ref, const RowMatrixX3i& F_ref,
                const detail::TriangleBvh& to_ref) {
  std::vector<char> away(Q.rows(), 0);
  tbb::parallel_for(0, int(Q.rows()), [&](int q) {
    Eigen::Vector3d x[5];
    corners_of(V, Q, q, x);
    x[4] = (x[0] + x[1] + x[2] + x[3]) / 4;
    Eigen::Vector3d reference = Eigen::Vector3d::Zero();
    for (const Eigen::Vector3d& p : x) {
      const int t = to_ref.closest(p).triangle;
      const Eigen::Vector3d a = V_ref.row(F_ref(t, 0)), b = V_ref.row(F_ref(t, 1)), c = V_ref.row(F_ref(t, 2));
      reference += (b - a).cross(c - a).normalized();
    }
    away[q] = centre_normal(x).dot(reference) < 0;
  });
  return int(std::count(away.begin(), away.end(), 1));
}

}  // namespace

QuadQuality quad_quality(const RowMatrixX3d& V, const RowMatrixX4i& Q, const RowMatrixX3d& V_ref,
                         const RowMatrixX3i& F_ref) {
  QuadQuality out;
  out.faces = int(Q.rows());
  out.vertices = int(V.rows());
  std::vector<std::pair<int, int>> edges;
  for (int q = 0; q < Q.rows(); ++q)
    for (int k = 0; k < 4; ++k) edges.emplace_back(std::minmax(Q(q, k), Q(q, (k + 1) % 4)));
  std::sort(edges.begin(), edges.end());
  edges.erase(std::unique(edges.begin(), edges.end()), edges.end());
  std::vector<int> valence(V.rows(), 0);
  for (const auto& [a, b] : edges) ++valence[a], ++valence[b];
  for (int v = 0; v < V.rows(); ++v) out.irregular += valence[v] != 4;
  out.euler = int(V.rows()) - int(edges.size()) + int(Q.rows());

  double sum = 0;
  out.min_scaled_jacobian = Q.rows() ? 1 : 0;
  for (int q = 0; q < Q.rows(); ++q) {
    Eigen::Vector3d x[4];
    corners_of(V, Q, q, x);
    const double j = scaled_jacobian(x);
    sum += j;
    out.inverted += j <= 0;
    out.min_scaled_jacobian = std::min(out.min_scaled_jacobian, j);
  }
  out.mean_scaled_jacobian = Q.rows() ? sum / Q.rows() : 0;

  const RowMatrixX3i T = quad_triangles(Q);  // the tree references it
  const detail::TriangleBvh to_ref(V_ref, F_ref), to_quads(V, T);
  out.turned_over = turned_over(V, Q, V_ref, F_ref, to_ref);
  const double diagonal = (V_ref.colwise().maxCoeff() - V_ref.colwise().minCoeff()).norm();
  out.hausdorff = std::max(farthest(samples(V, Q), to_ref), farthest(samples(V_ref, F_ref), to_quads)) / diagonal;
  return out;
}

// ============================================================================================
// Untangling
// ============================================================================================

namespace {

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
// otherwise cut across creases and uncover tips.
class SurfaceJacobians : public detail::ElementQuality {
 public:
  // Q #E by 4 the measured quads, patch #E their faces; input the polycube mesh whose V_mesh, F
  // and face_patch the surface projector holds.
  SurfaceJacobians(const RowMatrixX3d& V, const RowMatrixX4i& Q, const std::vector<int>& patch,
                   const detail::SurfaceProjector& surface, const Parameterization& input)
      : V_(V), Q_(Q), patch_(patch), surface_(surface), normals_(V, Q, patch, surface), owned_(Q.rows()) {
    std::vector<double> gap(Q.rows(), 0);
    tbb::parallel_for(0, int(Q.rows()), [&](int q) {
      for (int k = 0; k < 4; ++k) normals_.look_up(q, k), gap[q] = std::max(gap[q], this->gap(q, k));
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

  double element(int q) const override {
    thread_local std::vector<double> c;
    c.clear();
    corners(q, c);
    return *std::min_element(c.begin(), c.end());
  }

  void corners(int q, std::vector<double>& out) const override {
    normals_.corners(q, out);
  }

  bool fits(int v, const std::vector<int>& quads) const override {
    for (int q : quads) {
      for (int k = 0; k < 4; ++k)
        if (Q_(q, k) == v && gap(q, k) > bound_) return false;
      for (const auto& [i, limit] : owned_[q])
        if (nearest(q, points_[i]) > limit) return false;
    }
    return true;
  }

  void moved(int v, const std::vector<int>& quads) override {
    for (int q : quads)
      for (int k = 0; k < 4; ++k)
        if (Q_(q, k) == v) normals_.look_up(q, k);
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
  std::vector<char> node(mesh.V.rows(), 0), corner(mesh.V.rows(), 0), out(mesh.V.rows(), 0);
  for (int n = 0; n < mesh.node_vertex.size(); ++n) node[mesh.node_vertex[n]] = 1;
  for (int q : seeds)
    for (int k = 0; k < 4; ++k) corner[mesh.Q(q, k)] = node[mesh.Q(q, k)];
  for (int q = 0; q < mesh.Q.rows(); ++q)
    for (int k = 0; k < 4; ++k) {
      const int a = mesh.Q(q, k), b = mesh.Q(q, (k + 1) % 4);
      if (corner[a] && on[b].size() == 2) out[b] = 1;
      if (corner[b] && on[a].size() == 2) out[a] = 1;
    }
  return out;
}

}  // namespace

namespace {

// The least Jacobian of a quad's corners, each against the input's normal under it on the quad's
// patch: the measure of SurfaceJacobians.
double surface_jacobian(const QuadMesh& mesh, int q, const detail::SurfaceProjector& surface) {
  Eigen::Vector3d x[4], n[4];
  corners_of(mesh.V, mesh.Q, q, x);
  for (int k = 0; k < 4; ++k) n[k] = surface.normal_under(mesh.Q(q, k), mesh.face_patch[q], x[k]);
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

// The max-min rounds and the sweeps of untangle_quads around the `seeds`. The region around them
// moves; the ring beyond is measured too (it holds the other corners of the region's vertices).
void raise_around(QuadMesh& mesh, const Parameterization& param, const QuadUntangleOptions& options,
                  const std::vector<int>& seeds) {
  if (seeds.empty()) return;
  QuadRegion region(mesh.Q, int(mesh.V.rows()));
  for (int q : seeds) region.add(q);
  for (int ring = 0; ring < options.rings; ++ring) region.add_ring();
  const int moving = int(region.quads.size());
  region.add_ring();

  RowMatrixX4i Q(region.quads.size(), 4);  // the measured quads, the moving ones first
  std::vector<int> patch(region.quads.size());
  for (size_t e = 0; e < region.quads.size(); ++e) {
    Q.row(e) = mesh.Q.row(region.quads[e]);
    patch[e] = mesh.face_patch[region.quads[e]];
  }
  // Their patches hold every patch and arc of the moving vertices.
  std::vector<std::vector<int>> on = detail::vertex_patches(int(mesh.V.rows()), mesh.Q, mesh.face_patch, mesh.node_vertex);
  const detail::SurfaceProjector surface(param.V_mesh, param.F, param.face_patch, on, distinct(patch),
                                         options.leave_arcs ? next_to_corners(mesh, on, seeds) : std::vector<char>{});
  SurfaceJacobians quality(mesh.V, Q, patch, surface, param);
  detail::VertexSmoother s(mesh.V, detail::RowMatrixXi(Q), {{0, 1}, {1, 2}, {2, 3}, {3, 0}}, quality,
                           {int(mesh.V.rows()), &surface});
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
// from the height each vertex had. Kept where fewer quads fold and none more is turned over.
// A group whose normals spread too far for one plane (their mean under half a unit) stays.
void untangle_group_in_plane(QuadMesh& mesh, const std::vector<int>& quads, const std::vector<char>& held,
                             const detail::SurfaceProjector& surface) {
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
  detail::untangle(F, reference, fixed, 0.0, ParameterizationOptions::Untangle{}, X);
  for (int i = 0; i < n; ++i)
    if (!fixed[i]) {
      const double height = (before.row(i).transpose() - origin).dot(normal);
      const Eigen::Vector3d x = origin + X(i, 0) * t1 + X(i, 1) * t2 + height * normal;
      mesh.V.row(global[i]) = surface.project(global[i], x.transpose());
    }
  if (!folds(mesh, quads, surface).better_than(was))
    for (int i = 0; i < n; ++i) mesh.V.row(global[i]) = before.row(i);
}

// The seeds and options.plane_rings rings of quads around them, group by group in a plane.
void untangle_in_plane(QuadMesh& mesh, const Parameterization& param, const QuadUntangleOptions& options,
                       const std::vector<int>& seeds) {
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
  for (const std::vector<int>& group : components(mesh.Q, int(mesh.V.rows()), region.quads))
    untangle_group_in_plane(mesh, group, held, surface);
}

// Max-min passes, each around the quads under `below` after the last, while one raises the
// minimum (a pass leaves quads it pushed under `below` next to its region unseeded).
void raise_passes(QuadMesh& mesh, const Parameterization& param, const QuadUntangleOptions& options,
                  const detail::SurfaceProjector& surface) {
  double before = 0, after = 0;
  std::vector<int> seeds = quads_under(mesh, surface, options.below, &before);
  for (int pass = 0; pass < options.passes && !seeds.empty(); ++pass, before = after) {
    raise_around(mesh, param, options, seeds);
    seeds = quads_under(mesh, surface, options.below, &after);
    if (!(after > before)) break;
  }
}

}  // namespace

void untangle_quads(QuadMesh& mesh, const Parameterization& param, const QuadUntangleOptions& options) {
  const detail::SurfaceProjector surface(
      param.V_mesh, param.F, param.face_patch,
      detail::vertex_patches(int(mesh.V.rows()), mesh.Q, mesh.face_patch, mesh.node_vertex));
  raise_passes(mesh, param, options, surface);
  // Folded: a corner <= 0 by Verdict's measure or against the input's normal under it (quad_quality
  // counts Verdict's alone).
  const std::vector<int> folded = quads_under(mesh, surface, std::numeric_limits<double>::denorm_min());
  if (options.plane_rings == 0 || folded.empty()) return;
  untangle_in_plane(mesh, param, options, folded);
  raise_passes(mesh, param, options, surface);
}

// ============================================================================================
// Pipeline
// ============================================================================================

QuadMeshResult quad_mesh(const Solution& solution, const RowMatrixX3d& V, const RowMatrixX3i& F,
                         const EmbeddingOptions& constraints, const QuadMeshOptions& options) {
  QuadMeshResult result;
  detail::StageTimer timer(result.time_ms);
  int stage = 0;
  const auto lap = [&, stages = options.measure ? 7 : 6](const char* name) {
    timer.lap(name);
    options.progress(++stage, stages);
  };
  const QuadUntangleOptions& u = options.untangle;
  if (options.refine.level < 0 || options.refine.level > 8 || options.faces < 0 || u.rings < 0 || u.rounds < 0 ||
      u.sweeps < 0 || u.plane_rings < 0 || u.passes < 0) {
    result.report.add({ErrorCode::InvalidArgument, "level must be in 0..8, faces and the untangling's rings, "
                       "rounds, sweeps, passes and plane rings >= 0", {}, {}, {}, {}, {}});
    return result;
  }
  IntegerPolycubeOptions grid = options.grid;
  if (options.faces > 0)
    grid.cells = std::max(1, int(std::lround(options.faces / std::pow(4.0, options.refine.level))));
  IntegerPolycubeResult integer = integer_polycube(solution, constraints, grid);
  result.cube = std::move(integer.cube);
  result.report = std::move(integer.report);
  lap("integer");
  if (!result.report.ok()) return result;

  ParameterizationResult param = parameterize_on_grid(solution, result.cube, V, F, options.param);
  // Where rounding changed a face too much for a bijective map onto it with the input's arcs
  // where they are (cow: a notch of a fifth of a cell made a whole one, an arc vertex 0.2 cells
  // from it joined to one beyond it), the grid points go onto the solution's polycube instead.
  result.onto_solution = !param.report.ok();
  if (result.onto_solution) {
    ParameterizationResult own = parameterize(solution, V, F, options.param);
    if (!own.report.ok()) {
      result.report = std::move(param.report);
      return result;
    }
    param = std::move(own);
  }
  lap("param");

  const QuadLayout coarse = quad_layout(result.cube);
  lap("layout");
  QuadLayout fine = refine_layout(coarse, result.cube, options.refine);
  lap("refine");
  QuadMesh& mesh = result.mesh;
  mesh.V_polycube = fine.V;
  if (result.onto_solution) fine.V = onto_polycube(fine, result.cube, solution.polycube);
  mesh.V = pull_back(fine, param.param);
  mesh.Q = fine.Q;
  mesh.face_patch = fine.face_patch;
  mesh.node_vertex = fine.node_vertex;
  mesh.coarse_faces = int(coarse.Q.rows());
  lap("pull_back");
  if (options.untangle.enabled) untangle_quads(mesh, param.param, options.untangle);
  lap("untangle");
  if (options.measure) {
    result.quality = quad_quality(mesh.V, mesh.Q, V, outward_faces(V, F));  // turned_over needs sides
    lap("quality");
  }
  result.surface = std::move(param.param);
  return result;
}

}  // namespace polycube
