// The quad mesh's figures (Verdict's scaled Jacobian, turned-over and folded quads, Hausdorff
// distance), for any quad mesh: the stage's, the hex mesh's boundary, QuadriFlow's for the
// comparison.
#include "polycube/quad_mesh.h"

#include "polycube/layout_graph.h"

#include "detail/mesh_topology.h"
#include "detail/quad_corners.h"
#include "detail/triangle_bvh.h"
#include "detail/unit_scale.h"

#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <limits>

namespace polycube {

namespace {

using detail::centre_normal;
using detail::corner_jacobian;
using detail::corners_of;
using detail::quad_triangles;

double scaled_jacobian(const Eigen::Vector3d x[4]) {
  for (int k = 0; k < 4; ++k)
    if ((x[(k + 1) % 4] - x[k]).norm() <= std::numeric_limits<double>::min()) return 0;
  const Eigen::Vector3d centre = centre_normal(x);
  double worst = 1;
  for (int k = 0; k < 4; ++k) worst = std::min(worst, corner_jacobian(x, k, centre));
  return std::max(-1.0, worst);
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
int turned_over(const RowMatrixX3d& V, const RowMatrixX4i& Q, const RowMatrixX3d& normal,
                const detail::TriangleBvh& to_ref) {
  std::vector<char> away(Q.rows(), 0);
  tbb::parallel_for(0, int(Q.rows()), [&](int q) {
    Eigen::Vector3d x[5];
    corners_of(V, Q, q, x);
    x[4] = (x[0] + x[1] + x[2] + x[3]) / 4;
    Eigen::Vector3d reference = Eigen::Vector3d::Zero();
    for (const Eigen::Vector3d& p : x) reference += normal.row(to_ref.closest(p).triangle).transpose();
    away[q] = centre_normal(x).dot(reference) < 0;
  });
  return int(std::count(away.begin(), away.end(), 1));
}

// The reference triangles as near to a point as the closest one, c: those that hold c, which is
// inside c.triangle, on one of its edges or at a vertex (its barycentric weights > 0 name the
// vertices it needs).
std::vector<int> nearest_triangles(const detail::ClosestPoint& c, const RowMatrixX3i& F, const detail::MeshTopology& topology) {
  std::vector<int> need;
  for (int i = 0; i < 3; ++i)
    if (c.barycentric[i] > 1e-9) need.push_back(F(c.triangle, i));
  if (need.size() == 3) return {c.triangle};
  std::vector<int> out;
  for (int k = topology.out_start[need[0]]; k < topology.out_start[need[0] + 1]; ++k) {
    const int f = detail::MeshTopology::face(topology.out_he[k]);
    if (std::all_of(need.begin(), need.end(), [&](int v) { return (F.row(f).array() == v).any(); })) out.push_back(f);
  }
  return out;
}

// Per quad, the least corner Jacobian against the reference's normal under that corner (see
// QuadQuality::folded): of equally near triangles (the point just inside the corner lies over a
// reference edge or vertex), the one that judges it better, whichever the tree returns. The
// worse would count a quad lying flat on a face as folded wherever its chord along a concave
// rim (a hole's) leaves the face by a hair: spool's cap quads, at 0 against the wall.
Eigen::VectorXd surface_jacobians(const RowMatrixX3d& V, const RowMatrixX4i& Q, const RowMatrixX3d& V_ref,
                                  const RowMatrixX3i& F_ref, const RowMatrixX3d& normal,
                                  const detail::TriangleBvh& to_ref) {
  const detail::MeshTopology topology = detail::build_topology(F_ref, int(V_ref.rows()));
  Eigen::VectorXd out(Q.rows());
  tbb::parallel_for(0, int(Q.rows()), [&](int q) {
    Eigen::Vector3d x[4];
    corners_of(V, Q, q, x);
    double worst = 1;
    for (int k = 0; k < 4; ++k) {
      double best = -1;
      for (int t : nearest_triangles(to_ref.closest(detail::inside_corner(x, k)), F_ref, topology))
        best = std::max(best, corner_jacobian(x, k, normal.row(t).transpose()));
      worst = std::min(worst, best);
    }
    out[q] = worst;
  });
  return out;
}

}  // namespace

QuadQuality quad_quality(const RowMatrixX3d& V, const RowMatrixX4i& Q, const RowMatrixX3d& V_ref,
                         const RowMatrixX3i& F_ref) {
  // At unit scale (squared distances overflow): every figure is scale-free.
  if (const int k = detail::unit_exponent(V_ref, F_ref))
    return quad_quality(detail::scaled(V, k), Q, detail::scaled(V_ref, k), F_ref);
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

  out.scaled_jacobian.resize(Q.rows());
  for (int q = 0; q < Q.rows(); ++q) {
    Eigen::Vector3d x[4];
    corners_of(V, Q, q, x);
    out.scaled_jacobian[q] = scaled_jacobian(x);
  }
  out.inverted = int((out.scaled_jacobian.array() <= 0).count());
  std::vector<double> shortest(Q.rows());
  for (int q = 0; q < Q.rows(); ++q) shortest[q] = detail::shortest_edge(V, Q, q);
  out.crushed = detail::crushed(std::move(shortest));
  out.min_scaled_jacobian = Q.rows() ? out.scaled_jacobian.minCoeff() : 0;
  out.mean_scaled_jacobian = Q.rows() ? out.scaled_jacobian.mean() : 0;

  const RowMatrixX3i T = quad_triangles(Q);  // the tree references it
  const detail::TriangleBvh to_ref(V_ref, F_ref), to_quads(V, T);
  // Unit normals (zero for a degenerate triangle, as Eigen's normalized() leaves it).
  RowMatrixX3d normal = triangle_area_vectors(V_ref, F_ref);
  for (int t = 0; t < normal.rows(); ++t) normal.row(t) = normal.row(t).normalized();
  out.turned_over = turned_over(V, Q, normal, to_ref);
  out.surface_jacobian = surface_jacobians(V, Q, V_ref, F_ref, normal, to_ref);
  out.folded = int((out.surface_jacobian.array() <= 0).count());
  out.min_surface_jacobian = Q.rows() ? out.surface_jacobian.minCoeff() : 0;
  const double diagonal = (V_ref.colwise().maxCoeff() - V_ref.colwise().minCoeff()).norm();
  out.hausdorff = std::max(farthest(samples(V, Q), to_ref), farthest(samples(V_ref, F_ref), to_quads)) / diagonal;
  return out;
}

}  // namespace polycube
