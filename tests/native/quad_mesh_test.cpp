// Quad meshing: on random deformed polycubes of genus 0..3 with holes, both schemes and several
// levels, the output is a closed, consistently oriented all-quad mesh of Euler characteristic
// 2 - 2g, on the input surface, without inverted quads, with 4^L quads per cell, and irregular
// exactly at the polycube's corners (valence 3 at +pi/2, 5 at -pi/2). The quality figures are
// checked on meshes whose answers are known.
#include "polycube/quad_mesh.h"

#include "detail/quad_corners.h"
#include "detail/triangle_bvh.h"
#include "fixtures.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <limits>
#include <map>
#include <memory>
#include <set>

namespace polycube {
namespace {

using testing::deformed;
using testing::diagonal;
using testing::expect_closed_oriented;
using testing::expect_each_refused;
using testing::has_code;

std::vector<int> valences(const RowMatrixX4i& Q, int n) {
  std::map<std::pair<int, int>, int> edges;
  for (int q = 0; q < Q.rows(); ++q)
    for (int k = 0; k < 4; ++k) ++edges[std::minmax(Q(q, k), Q(q, (k + 1) % 4))];
  std::vector<int> valence(n, 0);
  for (const auto& [e, count] : edges) ++valence[e.first], ++valence[e.second];
  return valence;
}

// In the polycube domain each quad lies in its face's plane and faces outward.
void expect_on_faces(const QuadMeshResult& r) {
  const QuadMesh& m = r.mesh;
  int off = 0, wrong = 0;
  for (int q = 0; q < m.Q.rows(); ++q) {
    const PolycubeFace& f = r.cube.polycube.faces[m.face_patch[q]];
    const double plane = r.cube.size * r.cube.offsets[f.patch];
    Eigen::Vector3d area = Eigen::Vector3d::Zero();
    for (int k = 0; k < 4; ++k) {
      off += std::abs(m.V_polycube(m.Q(q, k), f.axis) - plane) > 1e-12;
      area += m.V_polycube.row(m.Q(q, k)).transpose().cross(m.V_polycube.row(m.Q(q, (k + 1) % 4)).transpose());
    }
    wrong += !(area[f.axis] * f.sign > 0);
  }
  EXPECT_EQ(off, 0);
  EXPECT_EQ(wrong, 0);
}

void expect_quad_mesh(const RandomPolycube& in, const Solution& s, const QuadMeshResult& r, int level) {
  ASSERT_TRUE(r.report.ok()) << r.report.errors[0].message;
  EXPECT_FALSE(r.onto_solution);
  const QuadMesh& m = r.mesh;
  EXPECT_EQ(m.coarse_faces, r.cube.cells);
  EXPECT_EQ(m.Q.rows(), (1LL << (2 * level)) * m.coarse_faces);
  EXPECT_GE(m.Q.minCoeff(), 0);
  EXPECT_LT(m.Q.maxCoeff(), m.V.rows());
  expect_closed_oriented(m.Q);
  EXPECT_EQ(r.quality.euler, 2 - 2 * s.graph.genus);
  expect_on_faces(r);

  // On the input surface.
  const detail::TriangleBvh bvh(in.V, in.F);
  double worst = 0;
  for (int v = 0; v < m.V.rows(); ++v) worst = std::max(worst, bvh.closest(m.V.row(v).transpose()).squared_distance);
  EXPECT_LT(std::sqrt(worst), 1e-6 * diagonal(in.V));
  EXPECT_GT(r.quality.min_scaled_jacobian, 0);
  EXPECT_EQ(r.quality.inverted, 0);
  EXPECT_EQ(r.quality.turned_over, 0);
  EXPECT_LT(r.quality.hausdorff, 0.05);

  // Irregular exactly at the corners.
  const std::vector<int> valence = valences(m.Q, int(m.V.rows()));
  std::vector<char> corner(m.V.rows(), 0);
  for (int n = 0; n < s.graph.num_nodes(); ++n) {
    corner[m.node_vertex[n]] = 1;
    EXPECT_EQ(valence[m.node_vertex[n]], r.cube.polycube.curvature[n] > 0 ? 3 : 5) << "node " << n;
    EXPECT_LT((m.V.row(m.node_vertex[n]) - in.V.row(s.graph.nodes[n])).norm(), 1e-9 * diagonal(in.V));
  }
  int irregular_elsewhere = 0;
  for (int v = 0; v < m.V.rows(); ++v) irregular_elsewhere += !corner[v] && valence[v] != 4;
  EXPECT_EQ(irregular_elsewhere, 0);
  EXPECT_EQ(r.quality.irregular, s.graph.num_nodes());
}

TEST(QuadMesh, RandomPolycubesBilinear) {
  for (int genus = 0; genus <= 3; ++genus)
    for (std::uint64_t seed = 1; seed <= 2; ++seed) {
      SCOPED_TRACE(::testing::Message() << "genus " << genus << " seed " << seed);
      const RandomPolycube in = deformed(seed * 5 + genus, genus);
      const Solution s = solve(in.V, in.F, in.seams);
      ASSERT_TRUE(s.ok() && s.validity.valid);
      QuadMeshOptions o;
      o.grid.size = 0.03;
      o.refine.level = 1;
      expect_quad_mesh(in, s, quad_mesh(s, o), 1);
    }
}

TEST(QuadMesh, InwardMeshGivesTheOutwardQuads) {
  const RandomPolycube out = deformed(7, 1);
  RandomPolycube in = out;
  in.F = testing::reversed_winding(out.F);
  const Solution s = solve(in.V, in.F, in.seams);
  ASSERT_TRUE(s.ok() && s.validity.valid && s.graph.reoriented);
  QuadMeshOptions o;
  o.grid.size = 0.05;
  const QuadMeshResult r = quad_mesh(s, o);
  expect_quad_mesh(out, s, r, 1);  // turned_over 0: measured against the outward triangles
  const QuadMeshResult expected = quad_mesh(solve(out.V, out.F, out.seams), o);
  EXPECT_EQ(r.mesh.Q, expected.mesh.Q);
  EXPECT_EQ(r.mesh.V, expected.mesh.V);
}

TEST(QuadMesh, CatmullClarkAndLevels) {
  const RandomPolycube in = deformed(3, 1);
  const Solution s = solve(in.V, in.F, in.seams);
  ASSERT_TRUE(s.ok());
  for (auto scheme : {RefineOptions::Scheme::Bilinear, RefineOptions::Scheme::CatmullClark})
    for (int level : {0, 2}) {
      SCOPED_TRACE(::testing::Message() << "catmark " << (scheme == RefineOptions::Scheme::CatmullClark)
                                        << " level " << level);
      QuadMeshOptions o;
      o.grid.size = 0.05;
      o.refine.scheme = scheme;
      o.refine.level = level;
      expect_quad_mesh(in, s, quad_mesh(s, o), level);
    }
}

TEST(QuadMesh, FaceCountTarget) {
  const RandomPolycube in = deformed(4, 2);
  const Solution s = solve(in.V, in.F, in.seams);
  ASSERT_TRUE(s.ok());
  QuadMeshOptions o;
  o.faces = 8000;
  o.refine.level = 2;
  const QuadMeshResult r = quad_mesh(s, o);
  expect_quad_mesh(in, s, r, 2);
  EXPECT_NEAR(r.mesh.Q.rows() / 8000.0, 1.0, 0.1);
}

// Distance from x to the polyline P (vertex ids into V).
double to_polyline(const RowMatrixX3d& V, const std::vector<int>& P, const Eigen::RowVector3d& x) {
  double best = std::numeric_limits<double>::infinity();
  for (size_t i = 0; i + 1 < P.size(); ++i) {
    const Eigen::RowVector3d a = V.row(P[i]), d = V.row(P[i + 1]) - a;
    const double t = std::clamp((x - a).dot(d) / d.squaredNorm(), 0.0, 1.0);
    best = std::min(best, (a + t * d - x).norm());
  }
  return best;
}

// Each vertex where it may be: a corner where the pull-back put it, a vertex on a polycube edge
// on the arc between its two patches (next to a corner: on either patch), any other on its patch.
void expect_on_own_place(const RandomPolycube& in, const Solution& s, const QuadMesh& before, const QuadMesh& m) {
  std::vector<std::set<int>> patches(m.V.rows());
  for (int q = 0; q < m.Q.rows(); ++q)
    for (int k = 0; k < 4; ++k) patches[m.Q(q, k)].insert(m.face_patch[q]);
  std::vector<std::unique_ptr<detail::TriangleBvh>> patch_bvh;
  for (const Patch& p : s.graph.patches) patch_bvh.push_back(std::make_unique<detail::TriangleBvh>(in.V, in.F, p.faces));
  const double tolerance = 1e-6 * diagonal(in.V);
  std::vector<char> corner(m.V.rows(), 0), next_to_corner(m.V.rows(), 0);
  for (int n = 0; n < m.node_vertex.size(); ++n) {
    corner[m.node_vertex[n]] = 1;
    EXPECT_EQ(m.V.row(m.node_vertex[n]), before.V.row(m.node_vertex[n])) << "corner " << n;
  }
  for (int q = 0; q < m.Q.rows(); ++q)
    for (int k = 0; k < 4; ++k)
      if (corner[m.Q(q, k)]) next_to_corner[m.Q(q, (k + 1) % 4)] = next_to_corner[m.Q(q, (k + 3) % 4)] = 1;
  const auto off = [&](int patch, int v) {
    return std::sqrt(patch_bvh[patch]->closest(m.V.row(v).transpose()).squared_distance) > tolerance;
  };
  int off_patch = 0, off_arc = 0;
  for (int v = 0; v < m.V.rows(); ++v) {
    if (corner[v]) continue;
    const std::vector<int> p(patches[v].begin(), patches[v].end());
    ASSERT_LE(p.size(), 2u) << "vertex " << v << " is on more than two faces but no corner";
    if (p.size() == 1 || next_to_corner[v]) {  // next to a corner it may leave its arc
      off_patch += std::all_of(p.begin(), p.end(), [&](int patch) { return off(patch, v); });
      continue;
    }
    double d = std::numeric_limits<double>::infinity();
    for (const Arc& a : s.graph.arcs)
      if (std::minmax(a.left, a.right) == std::minmax(p[0], p[1])) d = std::min(d, to_polyline(in.V, a.vertices, m.V.row(v)));
    off_arc += d > tolerance;
  }
  EXPECT_EQ(off_patch, 0);
  EXPECT_EQ(off_arc, 0);
}

// quad_mesh() of `s` at cell size `size`, into `weak` with the untangler's options edited by
// `weaken` (it must leave folds, or the case shows nothing), then into `full` with the defaults.
void weakened_then_default(const Solution& s, double size, void (*weaken)(QuadUntangleOptions&), QuadMeshResult& weak,
                           QuadMeshResult& full) {
  QuadMeshOptions o;
  o.grid.size = size;
  weaken(o.untangle);
  weak = quad_mesh(s, o);
  ASSERT_TRUE(weak.report.ok());
  ASSERT_GT(weak.quality.inverted, 0) << "the case no longer folds: pick another";
  o.untangle = {};
  full = quad_mesh(s, o);
}

// Strongly smoothed polycubes at coarse cells fold a quad or two where the map is anisotropic
// (the proposals' CGAL meshes do so more). The untangling pass leaves none, never lowers the
// worst quad, keeps the connectivity, the corners, the arcs, the patches and the mean, and stays
// about as close to the input.
TEST(QuadUntangle, UnfoldsWhatThePullBackFolds) {
  struct Case {
    int genus;
    std::uint64_t seed;
    double bend, size;
  };
  for (const Case& c : {Case{0, 4, 0.0, 0.1}, Case{1, 3, 0.0, 0.1}, Case{1, 1, 1.0, 0.05}}) {
    SCOPED_TRACE(::testing::Message() << "genus " << c.genus << " seed " << c.seed << " bend " << c.bend);
    const RandomPolycube in = random_polycube(testing::generator_options(c.seed, c.genus, 3000, 1.0, c.bend));
    const Solution s = solve(in.V, in.F, in.seams);
    ASSERT_TRUE(s.ok() && s.validity.valid);
    QuadMeshResult off, on;
    ASSERT_NO_FATAL_FAILURE(weakened_then_default(s, c.size, [](QuadUntangleOptions& u) { u.enabled = false; }, off, on));
    expect_quad_mesh(in, s, on, 1);
    EXPECT_EQ(on.quality.inverted, 0);
    EXPECT_GE(on.quality.min_scaled_jacobian, off.quality.min_scaled_jacobian);
    EXPECT_GE(on.quality.mean_scaled_jacobian, off.quality.mean_scaled_jacobian - 0.002);
    EXPECT_LE(on.quality.hausdorff, 1.05 * off.quality.hausdorff);
    EXPECT_EQ(on.mesh.Q, off.mesh.Q);
    EXPECT_EQ(on.mesh.face_patch, off.mesh.face_patch);
    EXPECT_EQ(on.mesh.node_vertex, off.mesh.node_vertex);
    EXPECT_EQ(on.mesh.V_polycube, off.mesh.V_polycube);
    expect_on_own_place(in, s, off.mesh, on.mesh);
    EXPECT_GT(on.time_ms.at("untangle"), 0);
    EXPECT_EQ(off.time_ms.count("untangle"), 1u);
  }
}

// Strongly bent, smoothed polycubes at fine cells fold quads in groups (6 and 11 here) that the
// single-vertex moves leave folded. Untangled at once in a plane (plane_rings) they open, none
// turned over, with the vertices where they may be and about as close to the input.
TEST(QuadUntangle, FoldsSeveralQuadsWideOpenInAPlane) {
  for (double bend : {1.0, 1.5}) {
    SCOPED_TRACE(::testing::Message() << "bend " << bend);
    const RandomPolycube in = random_polycube(testing::generator_options(1, 0, 3000, 1.0, bend));
    const Solution s = solve(in.V, in.F, in.seams);
    ASSERT_TRUE(s.ok() && s.validity.valid);
    QuadMeshResult held, freed;  // without the plane, then with it
    ASSERT_NO_FATAL_FAILURE(weakened_then_default(s, 0.05, [](QuadUntangleOptions& u) { u.plane_rings = 0; }, held, freed));
    expect_quad_mesh(in, s, freed, 1);
    EXPECT_LE(freed.quality.hausdorff, 1.05 * held.quality.hausdorff);
    EXPECT_EQ(freed.mesh.Q, held.mesh.Q);
    expect_on_own_place(in, s, held.mesh, freed.mesh);
  }
}

// The generator's box with a roof: its top face's vertices rise linearly to a ridge along the
// line of mesh edges nearest 0.37 of the way across (off the middle, where the grid's lines of
// every size meet), 0.6 of the run on each side (a crease of 62 degrees or more), so that the
// top patch holds a sharp edge that no arc follows.
RandomPolycube roofed_box() {
  RandomPolycube in = testing::box(3000);
  const double top = in.V.col(2).maxCoeff(), lo = in.V.col(0).minCoeff(), hi = in.V.col(0).maxCoeff();
  const double along = lo + 0.37 * (hi - lo);
  double ridge = lo;
  for (int v = 0; v < in.V.rows(); ++v)
    if (in.V(v, 2) == top && std::abs(in.V(v, 0) - along) < std::abs(ridge - along)) ridge = in.V(v, 0);
  const double rise = 0.6 * std::min(ridge - lo, hi - ridge);
  for (int v = 0; v < in.V.rows(); ++v) {
    const double x = in.V(v, 0);
    if (in.V(v, 2) == top) in.V(v, 2) += rise * (x < ridge ? (x - lo) / (ridge - lo) : (hi - x) / (hi - ridge));
  }
  return in;
}

// The quads judged as tests/python/mesh_checks.py does: each corner against the normal of the
// input triangle nearest a point just inside the quad from it. The worst corner, and the quads
// whose corners lie over triangles more than 45 degrees apart (straddling a sharp edge).
std::pair<double, int> against_input(const RandomPolycube& in, const QuadMesh& m) {
  const detail::TriangleBvh bvh(in.V, in.F);
  double worst = 1;
  int straddling = 0;
  for (int q = 0; q < m.Q.rows(); ++q) {
    Eigen::Vector3d x[4], n[4], centre = Eigen::Vector3d::Zero();
    for (int k = 0; k < 4; ++k) x[k] = m.V.row(m.Q(q, k)).transpose(), centre += x[k] / 4;
    for (int k = 0; k < 4; ++k) {
      const int t = bvh.closest(x[k] + 1e-3 * (centre - x[k])).triangle;
      const Eigen::Vector3d a = in.V.row(in.F(t, 0)), b = in.V.row(in.F(t, 1)), c = in.V.row(in.F(t, 2));
      n[k] = (b - a).cross(c - a).normalized();
      const Eigen::Vector3d e_in = x[k] - x[(k + 3) % 4], e_out = x[(k + 1) % 4] - x[k];
      worst = std::min(worst, n[k].dot(e_in.cross(e_out)) / (e_in.norm() * e_out.norm()));
    }
    straddling += std::min({n[0].dot(n[1]), n[1].dot(n[2]), n[2].dot(n[3]), n[3].dot(n[0])}) < std::sqrt(0.5);
  }
  return {worst, straddling};
}

// Quads that straddle a crease inside a face lie over both of its sides; with crease_angle 45 the
// vertices nearer to it move onto it, so that a row of quad edges runs along it: at each cell
// size the straddling quads (12-36) are gone but for the two at the ridge's ends, where it meets
// the sides' arcs (arc vertices stay on their arcs), no quad is left under 0.6, the connectivity is the same and
// every vertex stays where it may be (the ridge lies on the top patch).
TEST(QuadUntangle, QuadEdgesFollowACreaseInsideAFace) {
  const RandomPolycube in = roofed_box();
  const Solution s = solve(in.V, in.F, in.seams);
  ASSERT_TRUE(s.ok() && s.validity.valid);
  for (double size : {0.03, 0.05, 0.08}) {
    SCOPED_TRACE(::testing::Message() << "size " << size);
    QuadMeshOptions o;
    o.grid.size = size;
    const QuadMeshResult off = quad_mesh(s, o);
    o.untangle.crease_angle = 45;
    const QuadMeshResult on = quad_mesh(s, o);
    ASSERT_TRUE(off.report.ok() && on.report.ok());
    const int straddling_off = against_input(in, off.mesh).second;
    const auto [worst_on, straddling_on] = against_input(in, on.mesh);
    ASSERT_GT(straddling_off, 0) << "the ridge lies on a line of the grid: pick another size";
    EXPECT_LE(straddling_on, 2);
    EXPECT_GT(worst_on, 0.6);
    expect_quad_mesh(in, s, on, 1);
    EXPECT_EQ(on.mesh.Q, off.mesh.Q);
    expect_on_own_place(in, s, off.mesh, on.mesh);
  }
}

TEST(QuadLayout, BoxCellsAreItsArea) {
  // An unposed, undeformed box: a x b x c cells give 2(ab + bc + ca) quads, 8 valence-3 corners.
  const RandomPolycube in = testing::box(1500);
  const Solution s = solve(in.V, in.F, in.seams);
  ASSERT_TRUE(s.ok());
  IntegerPolycubeOptions o;
  o.size = 0.04;
  const IntegerPolycube cube = integer_polycube(s, o).cube;
  const QuadLayout layout = quad_layout(cube);
  const Eigen::Vector3i extent = cube.nodes.colwise().maxCoeff() - cube.nodes.colwise().minCoeff();
  const int a = extent.x(), b = extent.y(), c = extent.z();
  EXPECT_EQ(layout.Q.rows(), 2 * (a * b + b * c + c * a));
  EXPECT_EQ(layout.V.rows(), 2 * (a * b + b * c + c * a) + 2);
  expect_closed_oriented(layout.Q);
  const std::vector<int> valence = valences(layout.Q, int(layout.V.rows()));
  for (int n = 0; n < layout.node_vertex.size(); ++n) EXPECT_EQ(valence[layout.node_vertex[n]], 3);
}

// The layout carried onto the solution's polycube: onto the integer polycube itself it stays put
// (mean value coordinates reproduce affine maps); onto the solution's, every vertex lies on the
// planes of all its quads' faces (both faces of an edge agree) and the corners on its corners.
TEST(QuadLayout, CarriedOntoTheSolutionsPolycube) {
  const RandomPolycube in = deformed(5, 1);
  const Solution s = solve(in.V, in.F, in.seams);
  ASSERT_TRUE(s.ok() && s.validity.valid);
  const IntegerPolycube cube = integer_polycube(s).cube;
  RefineOptions ro;
  ro.level = 2;
  const QuadLayout layout = refine_layout(quad_layout(cube), cube, ro);
  const RowMatrixX3d same = onto_polycube(layout, cube, cube.polycube);
  EXPECT_LT((same - layout.V).cwiseAbs().maxCoeff(), 1e-9);
  const RowMatrixX3d moved = onto_polycube(layout, cube, s.polycube);
  ASSERT_TRUE(moved.allFinite());
  EXPECT_GT((moved - layout.V).cwiseAbs().maxCoeff(), 0.1 * cube.size);  // the test means something
  int off_plane = 0;
  for (int q = 0; q < layout.Q.rows(); ++q) {
    const PolycubeFace& f = s.polycube.faces[layout.face_patch[q]];
    const double plane = s.polycube.nodes(f.loops[0][0], f.axis);
    for (int k = 0; k < 4; ++k) off_plane += std::abs(moved(layout.Q(q, k), f.axis) - plane) > 1e-12;
  }
  EXPECT_EQ(off_plane, 0);
  for (int n = 0; n < layout.node_vertex.size(); ++n)
    EXPECT_LT((moved.row(layout.node_vertex[n]) - s.polycube.nodes.row(n)).norm(), 1e-12) << "corner " << n;
}

// The unit cube as 6 outward quads V, Q and as their 12 triangles T.
struct UnitCube {
  RowMatrixX3d V = RowMatrixX3d(8, 3);
  RowMatrixX4i Q = RowMatrixX4i(6, 4);
  RowMatrixX3i T = RowMatrixX3i(12, 3);
  UnitCube() {
    for (int i = 0; i < 8; ++i) V.row(i) << (i & 1), (i >> 1) & 1, (i >> 2) & 1;
    Q << 0, 2, 3, 1, 4, 5, 7, 6, 0, 1, 5, 4, 2, 6, 7, 3, 0, 4, 6, 2, 1, 3, 7, 5;
    for (int q = 0; q < 6; ++q)
      T.row(2 * q) << Q(q, 0), Q(q, 1), Q(q, 2), T.row(2 * q + 1) << Q(q, 0), Q(q, 2), Q(q, 3);
  }
};

TEST(QuadQuality, KnownAnswers) {
  // The unit cube as 6 quads, against itself and against a copy with one corner pushed in.
  const UnitCube cube;
  const RowMatrixX3d& V = cube.V;
  const RowMatrixX4i& Q = cube.Q;
  const RowMatrixX3i& T = cube.T;
  const QuadQuality same = quad_quality(V, Q, V, T);
  EXPECT_EQ(same.faces, 6);
  EXPECT_EQ(same.irregular, 8);
  EXPECT_EQ(same.euler, 2);
  EXPECT_DOUBLE_EQ(same.min_scaled_jacobian, 1);
  EXPECT_DOUBLE_EQ(same.mean_scaled_jacobian, 1);
  EXPECT_NEAR(same.hausdorff, 0, 1e-15);
  EXPECT_EQ(same.turned_over, 0);
  EXPECT_EQ(same.folded, 0);
  EXPECT_DOUBLE_EQ(same.min_surface_jacobian, 1);

  RowMatrixX3d moved = V;
  moved.row(7) << 0.5, 0.5, 0.5;  // the corner at (1,1,1) to the centre
  const QuadQuality bent = quad_quality(moved, Q, V, T);
  EXPECT_LT(bent.min_scaled_jacobian, 1);
  // Per quad: the three faces round the moved corner are worse, the other three untouched.
  ASSERT_EQ(bent.scaled_jacobian.size(), 6);
  ASSERT_EQ(bent.surface_jacobian.size(), 6);
  for (int q = 0; q < 6; ++q) {
    const bool round_it = (Q.row(q).array() == 7).any();
    EXPECT_EQ(bent.scaled_jacobian[q] < 1, round_it) << q;
    EXPECT_EQ(bent.surface_jacobian[q] < 1, round_it) << q;
  }
  EXPECT_DOUBLE_EQ(bent.scaled_jacobian.minCoeff(), bent.min_scaled_jacobian);
  EXPECT_DOUBLE_EQ(bent.surface_jacobian.minCoeff(), bent.min_surface_jacobian);
  // At least the moved corner's depth 0.5, at most its distance sqrt(0.75) from where it was.
  EXPECT_GE(bent.hausdorff, 0.5 / std::sqrt(3.0) - 1e-12);
  EXPECT_LE(bent.hausdorff, std::sqrt(0.75) / std::sqrt(3.0) + 1e-12);
}

TEST(QuadQuality, CountsCrushedQuadsThatTheJacobianScoresPerfect) {
  // Three quads in a row, the middle one 0.005 wide: a rectangle (scaled Jacobian 1), crushed.
  RowMatrixX3d V(8, 3);
  const double x[4] = {0, 1, 1.005, 2.005};
  for (int i = 0; i < 4; ++i) V.row(2 * i) << x[i], 0, 0, V.row(2 * i + 1) << x[i], 1, 0;
  RowMatrixX4i Q(3, 4);
  for (int q = 0; q < 3; ++q) Q.row(q) << 2 * q, 2 * q + 2, 2 * q + 3, 2 * q + 1;
  const RowMatrixX3i T = detail::quad_triangles(Q);
  const QuadQuality thin = quad_quality(V, Q, V, T);
  EXPECT_EQ(thin.crushed, 1);
  EXPECT_DOUBLE_EQ(thin.min_scaled_jacobian, 1);
  EXPECT_EQ(thin.inverted + thin.folded, 0);
  // Scale-free: the same row at a millionth the size; and 0.02 wide is no longer crushed.
  EXPECT_EQ(quad_quality(1e-6 * V, Q, 1e-6 * V, T).crushed, 1);
  RowMatrixX3d wider = V;
  wider.col(0) = (wider.col(0).array() > 1.001).select(wider.col(0).array() + 0.015, wider.col(0));
  EXPECT_EQ(quad_quality(wider, Q, wider, T).crushed, 0);
  EXPECT_EQ(quad_quality(UnitCube().V, UnitCube().Q, UnitCube().V, UnitCube().T).crushed, 0);
}

// Quads turned over whole (their corners reversed) score a perfect scaled Jacobian, so only the
// reference's normal tells them: on the cube and on a quad mesh of a deformed polycube.
TEST(QuadQuality, CountsQuadsTurnedOver) {
  const UnitCube c;
  RowMatrixX4i flipped = c.Q;
  for (int q : {1, 4}) flipped.row(q) = c.Q.row(q).reverse();
  const QuadQuality cube = quad_quality(c.V, flipped, c.V, c.T);
  EXPECT_EQ(cube.inverted, 0);
  EXPECT_DOUBLE_EQ(cube.min_scaled_jacobian, 1);
  EXPECT_EQ(cube.turned_over, 2);
  EXPECT_EQ(cube.folded, 2);  // every corner against the face it lies on
  EXPECT_DOUBLE_EQ(cube.min_surface_jacobian, -1);
  for (int q = 0; q < 6; ++q) {  // which ones: the two turned over
    EXPECT_DOUBLE_EQ(cube.scaled_jacobian[q], 1) << q;
    EXPECT_DOUBLE_EQ(cube.surface_jacobian[q], q == 1 || q == 4 ? -1 : 1) << q;
  }

  const RandomPolycube in = deformed(3, 0);
  const Solution s = solve(in.V, in.F, in.seams);
  ASSERT_TRUE(s.ok() && s.validity.valid);
  const QuadMeshResult r = quad_mesh(s);
  ASSERT_TRUE(r.report.ok());
  ASSERT_EQ(r.quality.turned_over, 0);
  RowMatrixX4i turned = r.mesh.Q;
  int patch0 = 0;
  for (int q = 0; q < turned.rows(); ++q)
    if (r.mesh.face_patch[q] == 0) turned.row(q) = r.mesh.Q.row(q).reverse(), ++patch0;
  ASSERT_GT(patch0, 0);
  const QuadQuality flipped_patch = quad_quality(r.mesh.V, turned, in.V, in.F);
  EXPECT_EQ(flipped_patch.inverted, r.quality.inverted);
  EXPECT_DOUBLE_EQ(flipped_patch.min_scaled_jacobian, r.quality.min_scaled_jacobian);
  EXPECT_EQ(flipped_patch.turned_over, patch0);
}

// A square on the cube's top face sticking out half over its edge x = 1: its two corners beyond
// the edge lie over it, as near to the side x = 1 as to the top. The better of the two judges,
// whichever the tree returns: facing up, against the top (1), not folded; turned over, -1 against
// the top and 0 against the side: folded, which Verdict's measure (1 either way) misses.
TEST(QuadQuality, FoldedJudgesACornerOverAnEdgeByTheBetterSide) {
  const UnitCube cube;
  RowMatrixX3d V(4, 3);
  V << 0.5, 0, 1, 1.5, 0, 1, 1.5, 1, 1, 0.5, 1, 1;
  RowMatrixX4i Q(1, 4);
  Q << 0, 1, 2, 3;
  const QuadQuality up = quad_quality(V, Q, cube.V, cube.T);
  EXPECT_EQ(up.folded, 0);
  EXPECT_DOUBLE_EQ(up.min_surface_jacobian, 1);
  const RowMatrixX4i turned = Q.rowwise().reverse();
  const QuadQuality down = quad_quality(V, turned, cube.V, cube.T);
  EXPECT_EQ(down.inverted, 0);
  EXPECT_DOUBLE_EQ(down.min_scaled_jacobian, 1);
  EXPECT_EQ(down.folded, 1);
  EXPECT_DOUBLE_EQ(down.min_surface_jacobian, -1);  // its corners over the top face
}

TEST(QuadMesh, BadOptionsAndInvalidSolutionsAreReported) {
  const RandomPolycube in = deformed(6, 0);
  const Solution s = solve(in.V, in.F, in.seams);
  expect_each_refused<QuadMeshOptions>([&](const QuadMeshOptions& o) { return quad_mesh(s, o).report; },
                                       {[](QuadMeshOptions& o) { o.refine.level = 9; },
                                        [](QuadMeshOptions& o) { o.untangle.rings = -1; },
                                        [](QuadMeshOptions& o) { o.untangle.plane_rings = -1; },
                                        [](QuadMeshOptions& o) { o.untangle.passes = -1; },
                                        [](QuadMeshOptions& o) { o.untangle.crease_angle = -1; },
                                        [](QuadMeshOptions& o) { o.untangle.crease_angle = 180; },
                                        [](QuadMeshOptions& o) { o.untangle.crease_angle = NAN; },
                                        [](QuadMeshOptions& o) { o.grid.size = -1; }});
}

// Sizes that would take all memory or hours are refused before any grid is built: a cell size
// beyond the diagonal, a tiny one, a huge quad count, a deep refinement.
TEST(QuadMesh, OversizedGridsAreRefusedAtOnce) {
  const RandomPolycube in = deformed(6, 0);
  const Solution s = solve(in.V, in.F, in.seams);
  ASSERT_TRUE(s.ok() && s.validity.valid);
  const auto refused = [&](const QuadMeshOptions& o, const std::string& what) {
    const QuadMeshResult r = quad_mesh(s, o);
    EXPECT_EQ(r.mesh.Q.rows(), 0);
    ASSERT_TRUE(has_code(r.report, ErrorCode::InvalidArgument));
    EXPECT_NE(r.report.errors[0].message.find(what), std::string::npos) << r.report.errors[0].message;
  };
  QuadMeshOptions o;
  o.grid.size = 1e308;
  refused(o, "size must be in (0, 1]");
  o.grid.size = 1e-9;
  refused(o, "more than max_cells");
  o = {};
  o.faces = 1'000'000'000;
  refused(o, "max_faces");
  o = {};
  o.refine.level = 8;
  refused(o, "would make");
  o = {};
  o.grid.cells = 100;
  o.grid.max_cells = 99;  // the cap is an option, not a constant
  refused(o, "more than max_cells 99");
}

}  // namespace
}  // namespace polycube
