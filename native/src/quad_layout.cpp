// QuadLayout (paper Sec. 6.2): the unit cells of the integer polycube's faces, sharing the grid
// points on its edges, and their uniform refinement by OpenSubdiv.
#include "polycube/quad_mesh.h"

#include "detail/grid_key.h"
#include "detail/require.h"

#include <opensubdiv/far/primvarRefiner.h>
#include <opensubdiv/far/topologyDescriptor.h>

#include <algorithm>
#include <limits>
#include <memory>
#include <unordered_map>

namespace polycube {

namespace {

using detail::GridKey;
using namespace OpenSubdiv;

// ============================================================================================
// Coarse layout: unit cells of each face, grid points shared across the polycube's edges
// ============================================================================================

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

}  // namespace polycube
