// The pull-back (paper Sec. 6.2): points on the integer polycube carried onto the input through
// the polycube mesh, the map parameterized again onto that polycube (or, where it folds, the
// points carried onto the solution's polycube first).
#include "polycube/quad_mesh.h"

#include "detail/require.h"
#include "detail/triangle_bvh.h"

#include <tbb/parallel_for.h>

#include <cmath>
#include <memory>

namespace polycube {

// Factored out of quad_mesh() for hex_mesh(), which needs the same polycube mesh.
ParameterizationResult parameterize_on_grid(const Solution& solution, const IntegerPolycube& cube,
                                            const ParameterizationOptions& options) {
  Solution on_grid = solution;
  on_grid.embedding.offsets = cube.size * cube.offsets.cast<double>();
  on_grid.polycube = cube.polycube;
  on_grid.validity = cube.validity;
  return parameterize(on_grid, options);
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

}  // namespace polycube
