#include "polycube/hex_mesh.h"

#include "detail/grid_key.h"
#include "detail/quad_corners.h"
#include "detail/require.h"
#include "detail/stage_timer.h"
#include "detail/unit_scale.h"
#include "detail/untangle.h"
#include "detail/vertex_smoother.h"
#include "polycube/quad_mesh.h"
#include "scaled_solution.h"

#include <Eigen/IterativeLinearSolvers>

#include <tbb/parallel_for.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <memory>
#include <numeric>
#include <stdexcept>
#include <unordered_map>
#include <unordered_set>

namespace polycube {

namespace {

using detail::GridKey;

// Corner k of a unit cell in VTK order: x, y, z offsets.
constexpr int kCorner[8][3] = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0},
                               {0, 0, 1}, {1, 0, 1}, {1, 1, 1}, {0, 1, 1}};

// ============================================================================================
// Hex grid
// ============================================================================================

Eigen::Vector3i grid_point(const IntegerPolycube& cube, const Eigen::RowVector3d& local) {
  return (local / cube.size).array().round().cast<int>().transpose();
}

// Scan lines along x through the cell centres (y + 1/2, z + 1/2): the x-normal surface quads
// are their crossings; a valid polycube is closed, so crossings pair up into inside runs.
std::vector<Eigen::Vector3i> inside_cells(const IntegerPolycube& cube, const QuadLayout& layout) {
  std::map<std::pair<int, int>, std::vector<int>> crossings;
  for (int q = 0; q < layout.Q.rows(); ++q) {
    if (cube.polycube.faces[layout.face_patch[q]].axis != 0) continue;
    Eigen::Vector3i lo = grid_point(cube, layout.V.row(layout.Q(q, 0)));
    for (int k = 1; k < 4; ++k) lo = lo.cwiseMin(grid_point(cube, layout.V.row(layout.Q(q, k))));
    crossings[{lo.y(), lo.z()}].push_back(lo.x());
  }
  std::vector<Eigen::Vector3i> cells;
  for (auto& [line, xs] : crossings) {
    std::sort(xs.begin(), xs.end());
    POLYCUBE_REQUIRE(xs.size() % 2 == 0, "a scan line crosses the polycube an odd number of times");
    for (size_t k = 0; k < xs.size(); k += 2)
      for (int x = xs[k]; x < xs[k + 1]; ++x) cells.emplace_back(x, line.first, line.second);
  }
  return cells;
}

// Where a surface grid point goes when the cell grid shrinks by `depth`: along each axis away
// from the side without cells (the corner of the polycube offset inward), or not at all when
// both sides have cells. The sum of (cell centre - p) over the cells at p tells the sides.
Eigen::Vector3d shrunk(const Eigen::Vector3i& p, const std::unordered_set<Eigen::Vector3i, GridKey>& cells,
                       double depth) {
  Eigen::Vector3d side = Eigen::Vector3d::Zero();
  for (int k = 0; k < 8; ++k) {
    const Eigen::Vector3i c = p - Eigen::Vector3i(kCorner[k][0], kCorner[k][1], kCorner[k][2]);
    if (cells.count(c)) side += c.cast<double>() + Eigen::Vector3d::Constant(0.5) - p.cast<double>();
  }
  Eigen::Vector3d out = p.cast<double>();
  for (int a = 0; a < 3; ++a)
    if (std::abs(side[a]) > 1e-9) out[a] += depth * (side[a] > 0 ? 1 : -1);
  return out;
}

}  // namespace

HexGrid hex_grid(const IntegerPolycube& cube, const QuadLayout& layout, const HexGridOptions& options) {
  POLYCUBE_REQUIRE(!options.padding || (options.padding_depth > 0 && options.padding_depth < 0.5),
                   "padding depth must be in (0, 1/2) cells");
  const std::vector<Eigen::Vector3i> cells = inside_cells(cube, layout);
  const std::unordered_set<Eigen::Vector3i, GridKey> cell_set(cells.begin(), cells.end());

  // Surface vertices first, in the layout's order; interior grid points and the shrunk copies
  // of the surface ones after.
  std::unordered_map<Eigen::Vector3i, int, GridKey> surface_id, inner_id;
  std::vector<Eigen::Vector3d> points;
  for (int v = 0; v < layout.V.rows(); ++v) {
    const Eigen::Vector3i p = grid_point(cube, layout.V.row(v));
    surface_id.emplace(p, v);
    points.push_back(p.cast<double>());
  }
  auto inner = [&](const Eigen::Vector3i& p) {  // the cell grid's vertex at p
    const auto s = surface_id.find(p);
    if (s != surface_id.end() && !options.padding) return s->second;
    const auto [it, fresh] = inner_id.emplace(p, int(points.size()));
    if (fresh) points.push_back(s == surface_id.end() ? p.cast<double>() : shrunk(p, cell_set, options.padding_depth));
    return it->second;
  };
  HexGrid grid;
  grid.surface = int(layout.V.rows());
  grid.cells = int(cells.size());
  grid.padding = options.padding ? int(layout.Q.rows()) : 0;
  grid.H.resize(grid.cells + grid.padding, 8);
  for (int c = 0; c < grid.cells; ++c)
    for (int k = 0; k < 8; ++k)
      grid.H(c, k) = inner(cells[c] + Eigen::Vector3i(kCorner[k][0], kCorner[k][1], kCorner[k][2]));
  // A surface quad faces outward, so its shrunk copy is the bottom and it is the top.
  for (int q = 0; q < grid.padding; ++q)
    for (int k = 0; k < 4; ++k) {
      grid.H(grid.cells + q, k) = inner_id.at(grid_point(cube, layout.V.row(layout.Q(q, k))));
      grid.H(grid.cells + q, k + 4) = layout.Q(q, k);
    }
  grid.V.resize(points.size(), 3);
  for (size_t v = 0; v < points.size(); ++v) grid.V.row(v) = cube.size * points[v].transpose();
  return grid;
}

// ============================================================================================
// Quality
// ============================================================================================

namespace {

// The three edge neighbours of each corner, ordered so that their triple product is positive on
// the unit cube (Verdict's).
constexpr int kNeighbours[8][3] = {{1, 3, 4}, {2, 0, 5}, {3, 1, 6}, {0, 2, 7},
                                   {7, 5, 0}, {4, 6, 1}, {5, 7, 2}, {6, 4, 3}};
// Faces counter-clockwise seen from outside.
constexpr int kFaces[6][4] = {{0, 3, 2, 1}, {4, 5, 6, 7}, {0, 1, 5, 4},
                              {1, 2, 6, 5}, {2, 3, 7, 6}, {3, 0, 4, 7}};

}  // namespace

namespace {

// The 12 edges of a hex (VTK order), and per corner its edges towards kNeighbours[k]: edge
// index + 1, negative where the edge runs into the corner.
constexpr int kEdges[12][2] = {{0, 1}, {1, 2}, {2, 3}, {3, 0}, {4, 5}, {5, 6},
                               {6, 7}, {7, 4}, {0, 4}, {1, 5}, {2, 6}, {3, 7}};
constexpr int kCornerEdges[8][3] = {{1, -4, 9},  {2, -1, 10}, {3, -2, 11}, {4, -3, 12},
                                    {-8, 5, -9}, {-5, 6, -10}, {-6, 7, -11}, {-7, 8, -12}};

// The 8 corners' scaled Jacobians into out (each edge normalized once); false, out unset,
// when an edge has zero length.
bool corner_jacobians(const RowMatrixX3d& V, const Eigen::Matrix<int, 1, 8>& hex, double out[8]) {
  Eigen::Vector3d unit[12];
  for (int e = 0; e < 12; ++e) {
    unit[e] = (V.row(hex[kEdges[e][1]]) - V.row(hex[kEdges[e][0]])).transpose();
    const double length = unit[e].norm();
    if (length <= std::numeric_limits<double>::min()) return false;
    unit[e] /= length;
  }
  const auto edge = [&](int signed_index) {
    return signed_index > 0 ? unit[signed_index - 1] : Eigen::Vector3d(-unit[-signed_index - 1]);
  };
  for (int k = 0; k < 8; ++k)
    out[k] = edge(kCornerEdges[k][0]).dot(edge(kCornerEdges[k][1]).cross(edge(kCornerEdges[k][2])));
  return true;
}

double shortest_edge(const RowMatrixX3d& V, const Eigen::Matrix<int, 1, 8>& hex) {
  double d = std::numeric_limits<double>::infinity();
  for (const auto& e : kEdges) d = std::min(d, (V.row(hex[e[1]]) - V.row(hex[e[0]])).norm());
  return d;
}

}  // namespace

double hex_scaled_jacobian(const RowMatrixX3d& V, const Eigen::Matrix<int, 1, 8>& hex) {
  double j[8];
  return corner_jacobians(V, hex, j) ? std::min(1.0, *std::min_element(j, j + 8)) : 0;
}

HexFaces hex_faces(const RowMatrixX8i& H) {
  std::map<std::array<int, 4>, int> row;  // sorted ids -> face
  std::vector<Eigen::Vector4i> quads;
  std::vector<Eigen::Vector2i> hexes;
  for (int h = 0; h < H.rows(); ++h)
    for (const auto& f : kFaces) {
      const Eigen::Vector4i q(H(h, f[0]), H(h, f[1]), H(h, f[2]), H(h, f[3]));
      std::array<int, 4> key{q[0], q[1], q[2], q[3]};
      std::sort(key.begin(), key.end());
      const auto [it, fresh] = row.emplace(key, int(quads.size()));
      if (fresh) {
        quads.push_back(q);
        hexes.emplace_back(h, -1);
      } else if (hexes[it->second][1] < 0) {
        hexes[it->second][1] = h;
      } else {
        throw std::invalid_argument("hex_faces: a face of more than two hexes");
      }
    }
  HexFaces out;
  out.quads.resize(Eigen::Index(quads.size()), 4);
  out.hexes.resize(Eigen::Index(hexes.size()), 2);
  for (size_t q = 0; q < quads.size(); ++q) {
    out.quads.row(Eigen::Index(q)) = quads[q].transpose();
    out.hexes.row(Eigen::Index(q)) = hexes[q].transpose();
  }
  return out;
}

RowMatrixX4i boundary_quads(const RowMatrixX8i& H) {
  std::map<std::array<int, 4>, std::pair<int, Eigen::Vector4i>> faces;  // sorted ids -> count, face
  for (int h = 0; h < H.rows(); ++h)
    for (const auto& f : kFaces) {
      const Eigen::Vector4i q(H(h, f[0]), H(h, f[1]), H(h, f[2]), H(h, f[3]));
      std::array<int, 4> key{q[0], q[1], q[2], q[3]};
      std::sort(key.begin(), key.end());
      auto& entry = faces[key];
      ++entry.first;
      entry.second = q;
    }
  std::vector<Eigen::Vector4i> once;
  for (const auto& [key, entry] : faces)
    if (entry.first == 1) once.push_back(entry.second);
  RowMatrixX4i Q(once.size(), 4);
  for (size_t q = 0; q < once.size(); ++q) Q.row(q) = once[q].transpose();
  return Q;
}

HexQuality hex_quality(const RowMatrixX3d& V, const RowMatrixX8i& H, const RowMatrixX3d& V_ref,
                       const RowMatrixX3i& F_ref) {
  // At unit scale (squared distances overflow): every figure is scale-free.
  if (const int k = detail::unit_exponent(V_ref, F_ref))
    return hex_quality(detail::scaled(V, k), H, detail::scaled(V_ref, k), F_ref);
  HexQuality out;
  out.hexes = int(H.rows());
  out.vertices = int(V.rows());
  out.histogram.assign(20, 0);
  Eigen::VectorXd& sj = out.scaled_jacobian;
  sj.resize(H.rows());
  tbb::parallel_for(0, int(H.rows()), [&](int h) { sj[h] = hex_scaled_jacobian(V, H.row(h)); });
  for (double j : sj) ++out.histogram[std::clamp(int(std::floor((j + 1) * 10)), 0, 19)];
  out.inverted = int((sj.array() <= 0).count());
  std::vector<double> shortest(H.rows());
  tbb::parallel_for(0, int(H.rows()), [&](int h) { shortest[h] = shortest_edge(V, H.row(h)); });
  out.crushed = detail::crushed(std::move(shortest));
  out.min_scaled_jacobian = H.rows() ? sj.minCoeff() : 0;
  out.mean_scaled_jacobian = H.rows() ? sj.mean() : 0;
  // The boundary's own vertices only, so that quad_quality's V - E + F is the surface's.
  out.boundary = boundary_quads(H);
  RowMatrixX4i B = out.boundary;
  out.boundary_quads = int(B.rows());
  std::vector<int> id(V.rows(), -1);
  int nb = 0;
  for (int i = 0; i < B.size(); ++i) {
    int& v = B.data()[i];
    if (id[v] < 0) id[v] = nb++;
    v = id[v];
  }
  RowMatrixX3d VB(nb, 3);
  for (int v = 0; v < V.rows(); ++v)
    if (id[v] >= 0) VB.row(id[v]) = V.row(v);
  const QuadQuality surface = quad_quality(VB, B, V_ref, F_ref);
  out.boundary_euler = surface.euler;
  out.boundary_folded = surface.folded;
  out.boundary_surface_jacobian = surface.surface_jacobian;
  out.hausdorff = surface.hausdorff;
  return out;
}

// ============================================================================================
// Smoothing
// ============================================================================================

namespace {

// The hexes' scaled Jacobians, as the smoother measures them, with the corners of their
// boundary faces against the input's normals under them (when a surface is given). Those
// normals are looked up where the vertices stay and kept until they move. A move that takes a
// hex's shortest edge under detail::kMinEdgeShare of what it was before is refused: the scaled
// Jacobian does not see lengths, and the max-min steps crushed padding hexes flat (pipe at 4,000
// cells: 66 with an edge under 1 % of the median one, none before the smoothing).
class HexJacobians : public detail::ElementQuality {
 public:
  HexJacobians(const RowMatrixX8i& H, const RowMatrixX3d& V, const HexBoundary* boundary,
               const detail::SurfaceProjector* surface)
      : H_(H), V_(V), faces_(H.rows()), floor_(H.rows()) {
    tbb::parallel_for(0, int(H.rows()), [&](int h) { floor_[h] = detail::kMinEdgeShare * shortest_edge(V, H.row(h)); });
    if (!boundary || !surface) return;
    normals_ = std::make_unique<detail::QuadCornerNormals>(
        V, boundary->quads, std::vector<int>(boundary->quad_patch.data(), boundary->quad_patch.data() + boundary->quad_patch.size()),
        *surface);
    std::map<std::array<int, 4>, int> quad;  // sorted ids -> boundary quad
    for (int b = 0; b < boundary->quads.rows(); ++b) {
      std::array<int, 4> key{boundary->quads(b, 0), boundary->quads(b, 1), boundary->quads(b, 2), boundary->quads(b, 3)};
      std::sort(key.begin(), key.end());
      quad.emplace(key, b);
    }
    for (int h = 0; h < H.rows(); ++h)
      for (const auto& f : kFaces) {
        std::array<int, 4> key{H(h, f[0]), H(h, f[1]), H(h, f[2]), H(h, f[3])};
        std::sort(key.begin(), key.end());
        if (const auto it = quad.find(key); it != quad.end()) faces_[h].push_back(it->second);
      }
    tbb::parallel_for(0, int(boundary->quads.rows()), [&](int b) {
      normals_->look_up(b);
    });
  }
  // The 8 corners (-1 each for a zero-length edge, as a penalty), then the boundary faces'.
  void corners(int h, std::vector<double>& out) const override {
    double j[8];
    if (!corner_jacobians(V_, H_.row(h), j)) std::fill(j, j + 8, -1.0);
    out.insert(out.end(), j, j + 8);
    for (int b : faces_[h]) normals_->corners(b, out);
  }
  bool fits(int /*v*/, const std::vector<int>& hexes) const override {
    return std::all_of(hexes.begin(), hexes.end(), [&](int h) { return shortest_edge(V_, H_.row(h)) >= floor_[h]; });
  }
  void moved(int v, const std::vector<int>& hexes) override {
    for (int h : hexes)
      for (int b : faces_[h]) normals_->moved(b, v);
  }

 private:
  const RowMatrixX8i& H_;
  const RowMatrixX3d& V_;
  std::vector<std::vector<int>> faces_;                // per hex: its boundary quads
  std::vector<double> floor_;                          // per hex: the least its edges may get
  std::unique_ptr<detail::QuadCornerNormals> normals_;  // the input's normal under their corners
};

// The arc vertices that share a boundary quad edge with a corner, where the input's two patches
// there are less than `degrees` apart, may leave their arcs.
void leave_smooth_arcs(const HexBoundary& boundary, const RowMatrixX3d& V, double degrees,
                       detail::SurfaceProjector& projector) {
  if (degrees <= 0) return;
  const double cos_min = std::cos(degrees * M_PI / 180);
  const auto& on = boundary.patches;
  std::vector<char> corner(on.size());
  std::transform(on.begin(), on.end(), corner.begin(), [](const std::vector<int>& p) { return p.size() == 3; });
  const std::vector<char> next = detail::arc_vertices_next_to(boundary.quads, on, corner);
  for (int v = 0; v < int(on.size()); ++v) {
    if (!next[v] || !projector.movable(v)) continue;
    const Eigen::Vector3d x = V.row(v).transpose();
    if (projector.normal(on[v][0], x).dot(projector.normal(on[v][1], x)) > cos_min) projector.leave_arc(v);
  }
}

}  // namespace

void smooth_hexes(const RowMatrixX8i& H, int fixed, const HexSmoothOptions& options, RowMatrixX3d& V,
                  const HexBoundary* boundary) {
  POLYCUBE_REQUIRE(!boundary || (int(boundary->patches.size()) == fixed && boundary->V && boundary->F &&
                                 boundary->face_patch && boundary->face_patch->size() == boundary->F->rows()),
                   "the boundary must give the patches of each of the first `fixed` vertices");
  std::unique_ptr<detail::SurfaceProjector> projector;
  if (boundary && options.slide_boundary && fixed > 0)
    projector = std::make_unique<detail::SurfaceProjector>(*boundary->V, *boundary->F, *boundary->face_patch,
                                                           boundary->patches);
  if (projector) leave_smooth_arcs(*boundary, V, options.leave_smooth_arcs, *projector);
  std::vector<std::pair<int, int>> edges;
  for (int k = 0; k < 8; ++k)
    for (int i = 0; i < 3; ++i) edges.emplace_back(k, kNeighbours[k][i]);
  HexJacobians quality(H, V, boundary, projector.get());
  detail::VertexSmoother s(V, detail::RowMatrixXi(H), edges, quality, {fixed, projector.get()});
  s.heartbeat = options.heartbeat;
  std::vector<int> all(H.rows());
  std::iota(all.begin(), all.end(), 0);
  std::vector<char> near_bad(V.rows(), 0);
  tbb::parallel_for(0, int(H.rows()), [&](int h) {
    if (quality.element(h) < options.sweep_below)
      for (int k = 0; k < 8; ++k) near_bad[H(h, k)] = 1;  // the same value from any thread
  });
  std::vector<int> movable;
  for (int v = 0; v < V.rows(); ++v)
    if (near_bad[v] && s.movable(v)) movable.push_back(v);
  s.sweeps(movable, options.iterations);
  s.raise_worst(all, options.worst_below, options.worst_rounds);
  // The max-min steps trade some mean for the minimum: smooth again around what they lifted.
  if (options.worst_rounds > 0) s.sweeps(movable, std::min(options.iterations, 5));
}

// ============================================================================================
// Pipeline
// ============================================================================================

namespace {

// The 8 corner tetrahedra of each hex: corner k and its three edge neighbours in Verdict's
// order, so that a tetrahedron's volume has the sign of its corner's scaled Jacobian.
detail::Simplices<3> corner_tets(const RowMatrixX8i& H) {
  detail::Simplices<3> T(8 * H.rows(), 4);
  for (int h = 0; h < H.rows(); ++h)
    for (int k = 0; k < 8; ++k)
      T.row(8 * h + k) << H(h, k), H(h, kNeighbours[k][0]), H(h, kNeighbours[k][1]), H(h, kNeighbours[k][2]);
  return T;
}

// What each hex should be: a cube of edge `edge`, the padding hexes boxes `depth` cells deep
// (their corners 4-7 on the surface). Per hex, not the grid's own positions: at a reflex corner
// of the polycube the shrunk grid inverts the cell opposite it (depth > 1/3), and the padding
// hexes round a convex edge are sheared, which the barrier would otherwise keep.
detail::ReferenceTets ideal_corner_tets(const HexGrid& grid, double depth, double edge) {
  const int nh = int(grid.H.rows());
  RowMatrixX3d P(8 * nh, 3);
  detail::Simplices<3> T(8 * nh, 4);
  for (int h = 0; h < nh; ++h) {
    const double dz = h < grid.cells ? 1.0 : depth;
    for (int k = 0; k < 8; ++k) {
      P.row(8 * h + k) << edge * kCorner[k][0], edge * kCorner[k][1], edge * dz * kCorner[k][2];
      T.row(8 * h + k) << 8 * h + k, 8 * h + kNeighbours[k][0], 8 * h + kNeighbours[k][1], 8 * h + kNeighbours[k][2];
    }
  }
  return detail::reference_tets(T, P, 1.0);
}

double total_volume(const detail::Simplices<3>& T, const RowMatrixX3d& X) {
  double v = 0;
  for (int t = 0; t < T.rows(); ++t) v += detail::tet_volume(X.row(T(t, 0)), X.row(T(t, 1)), X.row(T(t, 2)), X.row(T(t, 3)));
  return v;
}

// Interior rows of X minimizing the Dirichlet energy of the piecewise-linear map from the
// reference shapes over the corner tetrahedra, the surface rows held: a start for untangling.
// Conjugate gradients with an incomplete Cholesky preconditioner: 32 iterations on a 20K-vertex
// block, 4 times sooner than CHOLMOD's factorization of this 27-point stencil. One coordinate
// at a time, with a heartbeat between (a cancel waits for one column's solve at most).
void harmonic_interior(const detail::Simplices<3>& T, const detail::ReferenceTets& ref, int surface,
                       const Heartbeat& heartbeat, RowMatrixX3d& X) {
  const int n = int(X.rows()), ni = n - surface;
  if (ni == 0) return;
  std::vector<Eigen::Triplet<double>> entries;
  entries.reserve(16 * T.rows());
  for (int t = 0; t < T.rows(); ++t)
    for (int i = 0; i < 4; ++i)
      for (int j = 0; j < 4; ++j)
        entries.emplace_back(T(t, i), T(t, j),
                             ref.measure[t] * ref.grad.row(t).segment<3>(3 * i).dot(ref.grad.row(t).segment<3>(3 * j)));
  Eigen::SparseMatrix<double> L(n, n);
  L.setFromTriplets(entries.begin(), entries.end());
  const Eigen::SparseMatrix<double> L_II = L.bottomRightCorner(ni, ni), L_IB = L.bottomLeftCorner(ni, surface);
  Eigen::ConjugateGradient<Eigen::SparseMatrix<double>, Eigen::Lower | Eigen::Upper, Eigen::IncompleteCholesky<double>> solver;
  solver.setTolerance(1e-10);
  heartbeat();
  solver.compute(L_II);
  POLYCUBE_REQUIRE(solver.info() == Eigen::Success, "hex harmonic map: Laplacian not positive definite");
  const Eigen::MatrixXd rhs = -(L_IB * X.topRows(surface));
  for (int c = 0; c < 3; ++c) {
    heartbeat();
    X.bottomRows(ni).col(c) = solver.solve(rhs.col(c));
  }
}

}  // namespace

HexMeshResult hex_mesh(const Solution& solution, const HexMeshOptions& options) {
  if (const int k = unit_exponent(solution)) {  // at unit scale, the world positions scaled back
    HexMeshResult r = hex_mesh(scaled(solution, k), options);
    r.mesh.V = detail::scaled(r.mesh.V, -k);
    return r;
  }
  HexMeshResult result;
  detail::StageTimer timer(result.time_ms);
  // The surface's 6 stages, then the 5 below.
  int stage = 6;
  const auto lap = [&](const char* name) {
    timer.lap(name);
    options.progress(++stage, 11);
  };
  const HexGridOptions& lo = options.layout;
  if ((lo.padding && !(lo.padding_depth > 0 && lo.padding_depth < 0.5)) || options.smooth.iterations < 0) {
    result.report.add({ErrorCode::InvalidArgument, "padding_depth must be in (0, 1/2) and iterations >= 0", {}, {}, {}, {}, {}});
    return result;
  }
  QuadMeshOptions quads;
  quads.grid = options.grid;
  const double cube_side = std::cbrt(double(options.max_hexes));
  quads.grid.max_cells = std::min(quads.grid.max_cells, std::llround(6 * cube_side * cube_side));
  quads.refine.level = 0;
  quads.param = options.param;
  quads.untangle = options.surface;
  quads.measure = false;
  // Able to cancel when options.progress is, so that the surface's loops can.
  if (options.progress.can_cancel()) quads.progress = [&](int done, int) {
    options.progress(done, 11);
    return true;
  };
  else quads.progress = [&](int done, int) { options.progress(done, 11); };
  QuadMeshResult surface = quad_mesh(solution, quads);
  result.cube = std::move(surface.cube);
  result.report = std::move(surface.report);
  result.onto_solution = surface.onto_solution;
  timer.lap("surface");
  if (!result.report.ok()) return result;

  // The boundary quads are the layout's, in its vertex order: the grid's surface rows.
  const QuadLayout layout = quad_layout(result.cube);
  const HexGrid grid = hex_grid(result.cube, layout, lo);
  HexMesh& mesh = result.mesh;
  mesh.H = grid.H;
  mesh.V_polycube = grid.V;
  mesh.surface = grid.surface, mesh.cells = grid.cells, mesh.padding = grid.padding;
  mesh.V = RowMatrixX3d::Zero(grid.V.rows(), 3);
  mesh.V.topRows(grid.surface) = surface.mesh.V;
  const detail::Simplices<3> T = corner_tets(mesh.H);
  const double depth = lo.padding ? lo.padding_depth : 1.0;
  const detail::ReferenceTets unit = ideal_corner_tets(grid, depth, 1.0);
  lap("grid");

  harmonic_interior(T, unit, grid.surface, Heartbeat(options.progress, stage, 11), mesh.V);
  lap("harmonic");
  // The reference cubes at the mesh's own mean cell volume, so that det J = 1 is the ideal.
  const double volume = total_volume(T, mesh.V);
  const detail::ReferenceTets ref = ideal_corner_tets(grid, depth, std::cbrt(volume / unit.measure.sum()));
  const double min_volume = 1e-6 * volume / double(T.rows());
  const std::vector<int> folded = detail::folded_tets(T, mesh.V, min_volume);
  std::vector<int> folded_hexes(folded.size());
  std::transform(folded.begin(), folded.end(), folded_hexes.begin(), [](int t) { return t / 8; });
  result.initial_inverted = int(std::unique(folded_hexes.begin(), folded_hexes.end()) - folded_hexes.begin());
  if (!folded.empty()) {
    std::vector<char> fixed(mesh.V.rows(), 0);
    std::fill(fixed.begin(), fixed.begin() + grid.surface, 1);
    UntangleOptions untangle = options.untangle;
    untangle.heartbeat = Heartbeat(options.progress, stage, 11);
    detail::untangle(T, ref, fixed, min_volume, untangle, mesh.V);
  }
  lap("untangle");
  // The boundary vertices' patches: of their quads, all of a corner's (which stays put).
  const Parameterization& param = surface.surface;
  const HexBoundary boundary{&param.V_mesh, &param.F, &param.face_patch,
                             detail::vertex_patches(mesh.surface, layout.Q, layout.face_patch, layout.node_vertex),
                             layout.Q, layout.face_patch};
  HexSmoothOptions smooth = options.smooth;
  smooth.heartbeat = Heartbeat(options.progress, stage, 11);
  smooth_hexes(mesh.H, mesh.surface, smooth, mesh.V, &boundary);
  lap("smooth");
  result.quality = hex_quality(mesh.V, mesh.H, solution.input->V, solution.input->F);
  lap("quality");
  return result;
}

}  // namespace polycube
