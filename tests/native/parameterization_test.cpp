// Parameterization: the polycube mesh is checked against the polycube alone (every triangle in
// its face's plane, positive seen from outside, areas summing to the face's polygons) on random
// polycubes of genus 0..3 with holes and deformations, and on meshes made hard on purpose: thin
// triangles, zig-zag seams, tiny and huge patches, a face where plain Tutte folds, a bump that
// Tutte squeezes and the relaxation spreads out.
#include "polycube/parameterization.h"

#include "detail/split_chords.h"
#include "detail/untangle.h"
#include "detail/uv_pack.h"
#include "fixtures.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <set>

namespace polycube {
namespace {

using testing::Mesh;

Solution solved(const Mesh& m) {
  Solution s = solve(m.V, m.F, m.S);
  EXPECT_TRUE(s.ok());
  EXPECT_TRUE(s.validity.valid);
  return s;
}

// Area vector of a planar polygon in 3D (shoelace), independent of any 2D frame.
Eigen::Vector3d polygon_area(const RowMatrixX3d& P, const std::vector<int>& ids) {
  Eigen::Vector3d a = Eigen::Vector3d::Zero();
  for (size_t i = 0; i < ids.size(); ++i)
    a += 0.5 * P.row(ids[i]).transpose().cross(P.row(ids[(i + 1) % ids.size()]).transpose());
  return a;
}

// Bijectivity from the polycube alone: in plane, positive, and tiling each face exactly.
void expect_bijective(const Solution& s, const Mesh& in, const Parameterization& p) {
  const Polycube& pc = s.polycube;
  const int np = s.graph.num_patches();
  std::vector<double> covered(np, 0.0), face(np, 0.0);
  for (const PolycubeFace& f : pc.faces)
    for (const auto& poly : f.polygons) face[f.patch] += polygon_area(pc.nodes, poly)[f.axis] * f.sign;
  int off_plane = 0, bad = 0;
  for (int t = 0; t < p.F.rows(); ++t) {
    const int q = p.face_patch[t];
    const PolycubeFace& f = pc.faces[q];
    for (int i = 0; i < 3; ++i)
      off_plane += std::abs(p.V(p.F(t, i), f.axis) - s.embedding.offsets[q]) > 1e-12;
    const Eigen::Vector3d a = 0.5 * (p.V.row(p.F(t, 1)) - p.V.row(p.F(t, 0)))
                                        .cross(p.V.row(p.F(t, 2)) - p.V.row(p.F(t, 0)));
    const double signed_area = a[f.axis] * f.sign;
    bad += !(signed_area > 1e-12 * face[q]);
    covered[q] += signed_area;
  }
  EXPECT_EQ(off_plane, 0);
  EXPECT_EQ(bad, 0);
  for (int q = 0; q < np; ++q) EXPECT_NEAR(covered[q] / face[q], 1.0, 1e-9) << "patch " << q;
  EXPECT_EQ(p.inverted, 0);
  EXPECT_EQ(p.degenerate, 0);

  // The input's vertices keep their index; nodes sit on their corners; splits only append.
  ASSERT_EQ(p.V.rows(), in.V.rows() + p.split_vertices);
  EXPECT_EQ(p.V_mesh.topRows(in.V.rows()), in.V);
  for (int n = 0; n < s.graph.num_nodes(); ++n) EXPECT_EQ(p.V.row(s.graph.nodes[n]), pc.nodes.row(n));
  // Every input triangle is covered by its children exactly.
  const RowMatrixX3d a_in = triangle_area_vectors(in.V, in.F), a_out = triangle_area_vectors(p.V_mesh, p.F);
  RowMatrixX3d sum = RowMatrixX3d::Zero(in.F.rows(), 3);
  for (int t = 0; t < p.F.rows(); ++t) sum.row(p.parent_face[t]) += a_out.row(t);
  EXPECT_LT((sum - a_in).cwiseAbs().maxCoeff(), 1e-9 * a_in.rowwise().norm().maxCoeff());
  for (int t = 0; t < p.F.rows(); ++t) EXPECT_EQ(p.face_patch[t], s.graph.face_patch[p.parent_face[t]]);
}

// UVs: inside the unit square, not mirrored, one texel scale, islands apart.
void expect_uv_islands(const Solution& s, const Parameterization& p) {
  ASSERT_EQ(p.uv.rows(), 3 * p.F.rows());
  EXPECT_GE(p.uv.minCoeff(), 0.0);
  EXPECT_LE(p.uv.maxCoeff(), 1.0);
  const int np = s.graph.num_patches();
  std::vector<Eigen::AlignedBox2d> box(np);
  double ratio_min = 1e300, ratio_max = 0;
  for (int t = 0; t < p.F.rows(); ++t) {
    const Eigen::Vector2d a = p.uv.row(3 * t), b = p.uv.row(3 * t + 1), c = p.uv.row(3 * t + 2);
    const double uv_area = 0.5 * ((b - a).x() * (c - a).y() - (b - a).y() * (c - a).x());
    const double area = 0.5 * (p.V.row(p.F(t, 1)) - p.V.row(p.F(t, 0))).cross(p.V.row(p.F(t, 2)) - p.V.row(p.F(t, 0))).norm();
    ratio_min = std::min(ratio_min, uv_area / area), ratio_max = std::max(ratio_max, uv_area / area);
    box[p.face_patch[t]].extend(a).extend(b).extend(c);
  }
  EXPECT_GT(ratio_min, 0.0);
  EXPECT_NEAR(ratio_max / ratio_min, 1.0, 1e-6);
  int overlaps = 0;
  for (int i = 0; i < np; ++i)
    for (int j = i + 1; j < np; ++j) overlaps += !box[i].intersection(box[j]).isEmpty();
  EXPECT_EQ(overlaps, 0);
}

Parameterization expect_valid_map(const Mesh& m, const ParameterizationOptions& o = {}) {
  const Solution s = solved(m);
  ParameterizationResult r = parameterize(s, o);
  if (!r.report.ok()) {
    ADD_FAILURE() << r.report.errors[0].message;
    return {};
  }
  expect_bijective(s, m, r.param);
  expect_uv_islands(s, r.param);
  return r.param;
}

// A unit cube of 8 corners; faces as two triangles across a diagonal, or four around a centre.
Mesh cube(bool centres) {
  Mesh m;
  m.V.resize(8, 3);
  for (int i = 0; i < 8; ++i) m.V.row(i) << (i & 1), (i >> 1) & 1, (i >> 2) & 1;
  const int quads[6][4] = {{0, 2, 3, 1}, {4, 5, 7, 6}, {0, 1, 5, 4}, {2, 6, 7, 3}, {0, 4, 6, 2}, {1, 3, 7, 5}};
  std::vector<Eigen::Vector3i> tris;
  for (const auto& q : quads) {
    if (!centres) {
      tris.emplace_back(q[0], q[1], q[2]);
      tris.emplace_back(q[0], q[2], q[3]);
      continue;
    }
    const int c = int(m.V.rows());
    m.V.conservativeResize(c + 1, 3);
    m.V.row(c) = 0.25 * (m.V.row(q[0]) + m.V.row(q[1]) + m.V.row(q[2]) + m.V.row(q[3]));
    for (int i = 0; i < 4; ++i) tris.emplace_back(c, q[i], q[(i + 1) % 4]);
  }
  m.F.resize(int(tris.size()), 3);
  for (size_t t = 0; t < tris.size(); ++t) m.F.row(t) = tris[t].transpose();
  m.S.resize(12, 2);
  int k = 0;
  for (int i = 0; i < 8; ++i)
    for (int b = 1; b < 8; b <<= 1)
      if (!(i & b)) m.S.row(k++) << i, i | b;
  return m;
}

TEST(ParameterizationSmall, PatchesOfFourTrianglesMapExactly) {
  const Mesh m = cube(true);
  const Parameterization p = expect_valid_map(m);
  EXPECT_EQ(p.split_vertices, 0);
  EXPECT_EQ(p.F.rows(), 24);
  // The cube is its own polycube: an isometry up to scale.
  EXPECT_NEAR(p.dirichlet_max, 4.0, 1e-9);
  EXPECT_NEAR(p.area_ratio_max, 1.0, 1e-9);
}

TEST(ParameterizationSmall, DiagonalChordsAreSplitAtTheirMidpoints) {
  const Mesh m = cube(false);
  const Parameterization p = expect_valid_map(m);
  // Each face's diagonal joins two corners: one midpoint each, two triangles become four.
  EXPECT_EQ(p.split_vertices, 6);
  EXPECT_EQ(p.F.rows(), 24);
  for (int v = 8; v < 14; ++v) {
    const Eigen::RowVector3d c = p.V_mesh.row(v);
    EXPECT_EQ((c.array() == 0.5).count(), 2) << c;  // a face centre of the unit cube
  }
  std::vector<int> children(12, 0);
  for (int t = 0; t < p.F.rows(); ++t) ++children[p.parent_face[t]];
  for (int c : children) EXPECT_EQ(c, 2);
}

TEST(ParameterizationSplit, OnlyChordsAreSplitAndOrientationIsKept) {
  const Mesh m = cube(false);
  Eigen::VectorXi patch(12);
  for (int t = 0; t < 12; ++t) patch[t] = t / 2;
  const detail::SplitMesh s = detail::split_chords(m.V, m.F, patch, std::vector<char>(8, 1));
  ASSERT_EQ(s.V.rows(), 14);
  const RowMatrixX3d before = triangle_area_vectors(m.V, m.F), after = triangle_area_vectors(s.V, s.F);
  for (int t = 0; t < s.F.rows(); ++t) {
    EXPECT_NEAR(after.row(t).normalized().dot(before.row(s.parent_face[t]).normalized()), 1.0, 1e-12);
    EXPECT_NEAR(after.row(t).norm(), 0.5 * before.row(s.parent_face[t]).norm(), 1e-12);
  }
  // No seam vertex flagged: nothing is a chord.
  EXPECT_EQ(detail::split_chords(m.V, m.F, patch, std::vector<char>(8, 0)).V.rows(), 8);
}

TEST(ParameterizationUvPack, RectanglesFitApartAtOneScale) {
  std::vector<Eigen::Vector2d> sizes = {{4, 1}, {1, 3}, {2, 2}, {0.5, 0.1}, {1, 1}, {3, 0.2}};
  const detail::Packing p = detail::pack_rectangles(sizes, 0.01);
  EXPECT_GT(p.scale, 0.1);
  std::vector<Eigen::AlignedBox2d> boxes;
  for (size_t i = 0; i < sizes.size(); ++i) {
    const Eigen::Vector2d s = p.turned[i] ? Eigen::Vector2d(sizes[i].y(), sizes[i].x()) : sizes[i];
    boxes.emplace_back(p.origin[i], p.origin[i] + p.scale * s);
    EXPECT_GE(boxes.back().min().minCoeff(), 0.0);
    EXPECT_LE(boxes.back().max().maxCoeff(), 1.0);
  }
  for (size_t i = 0; i < boxes.size(); ++i)
    for (size_t j = i + 1; j < boxes.size(); ++j) EXPECT_TRUE(boxes[i].intersection(boxes[j]).isEmpty());
}

TEST(ParameterizationRandom, BijectiveOnGenus0To3WithHolesAndDeformations) {
  int holed = 0, non_convex = 0;
  for (int genus = 0; genus <= 3; ++genus)
    for (std::uint64_t seed = 1; seed <= 3; ++seed)
      for (bool deformed : {false, true}) {
        SCOPED_TRACE(::testing::Message() << "genus " << genus << " seed " << seed << " deformed " << deformed);
        RandomPolycubeOptions o;
        o.seed = seed;
        o.genus = genus;
        o.target_triangles = 3000;
        if (deformed) o.smooth = 0.4, o.noise = 0.2, o.bend = 0.3;
        const Mesh m = testing::from(random_polycube(o));
        const Solution s = solved(m);
        for (const Patch& patch : s.graph.patches) {
          holed += patch.loops.size() > 1;
          non_convex += patch.loops.size() == 1 && patch.loops[0].arcs.size() > 4;
        }
        for (auto w : {ParameterizationOptions::Weights::Cotangent, ParameterizationOptions::Weights::Uniform}) {
          ParameterizationOptions po;
          po.weights = w;
          const Parameterization p = expect_valid_map(m, po);
          EXPECT_GT(p.dirichlet_mean, 4.0 - 1e-9);
          EXPECT_LE(p.dirichlet_mean, p.dirichlet_max);
          EXPECT_GE(p.area_ratio_mean, 1.0 - 1e-12);
        }
      }
  // The sweep does reach the cases Tutte alone cannot handle.
  EXPECT_GT(holed, 0);
  EXPECT_GT(non_convex, 0);
}

// An L-shaped face (one loop, 6 corners) whose notch is pushed far deeper on the polycube than
// on the mesh: the uniform Tutte map with its loop fixed folds, the final map does not.
TEST(ParameterizationTutte, FoldsOnANonConvexFaceAreRemoved) {
  ParameterizationOptions plain;
  plain.weights = ParameterizationOptions::Weights::Uniform;
  int shown = 0;
  for (std::uint64_t seed = 1; seed <= 8 && shown == 0; ++seed) {
    RandomPolycubeOptions o;
    o.seed = seed;
    o.boxes = 1;
    o.face_with_hole = false;
    o.target_triangles = 3000;
    const Mesh m = testing::from(random_polycube(o));
    const Solution base = solved(m);
    for (int q = 0; q < base.graph.num_patches() && shown == 0; ++q) {
      const PolycubeFace& f = base.polycube.faces[q];
      if (f.loops.size() != 1 || f.loops[0].size() != 6) continue;
      // The notch's two walls are the patches across the arcs at the reflex corner; moving
      // one of them into the face deepens the notch.
      for (const int arc : base.graph.patches[q].loops[0].arcs) {
        const Arc& a = base.graph.arcs[arc];
        const int wall = a.left == q ? a.right : a.left;
        for (double step : {-0.6, 0.6}) {
          Solution s = base;
          const double extent = (base.polycube.nodes.colwise().maxCoeff() - base.polycube.nodes.colwise().minCoeff()).maxCoeff();
          s.embedding.offsets[wall] += step * 0.5 * extent;
          s.polycube = build_polycube(s.graph, s.embedding.space, s.embedding.offsets);
          s.validity = check_validity(s.graph, s.embedding.space, s.embedding.offsets);
          if (!s.validity.valid) continue;
          const ParameterizationResult r = parameterize(s, plain);
          if (r.param.initial_folds[q] == 0) continue;
          SCOPED_TRACE(::testing::Message() << "seed " << seed << " face " << q << " wall " << wall);
          EXPECT_TRUE(r.report.ok());
          expect_bijective(s, m, r.param);
          ++shown;
          break;
        }
        if (shown) break;
      }
    }
  }
  EXPECT_EQ(shown, 1);
}

// The solution of a smoothed random polycube of this genus and seed with its offsets moved at
// random (kept valid): the polycube no longer looks like the mesh.
std::pair<Mesh, Solution> unlike_its_mesh(int genus, std::uint64_t seed) {
  const Mesh m = testing::from(random_polycube(testing::generator_options(seed, genus, 3000, 0.3)));
  Solution s = solved(m);
  const Eigen::VectorXd base = s.embedding.offsets;
  const double extent = (s.polycube.nodes.colwise().maxCoeff() - s.polycube.nodes.colwise().minCoeff()).maxCoeff();
  std::srand(unsigned(seed + 10 * genus));
  bool valid = false;
  for (int attempt = 0; attempt < 200 && !valid; ++attempt) {
    const double amplitude = 0.3 * extent * (1.0 - attempt / 200.0);
    s.embedding.offsets = base + amplitude * Eigen::VectorXd::Random(base.size());
    s.validity = check_validity(s.graph, s.embedding.space, s.embedding.offsets);
    valid = s.validity.valid;
  }
  EXPECT_TRUE(valid);
  s.polycube = build_polycube(s.graph, s.embedding.space, s.embedding.offsets);
  return {m, s};
}

// Offsets moved at random: holes sit elsewhere on their faces, and the initial maps fold, on
// faces with and without holes.
TEST(ParameterizationUntangle, PolycubesUnlikeTheirMesh) {
  int holed_folds = 0, plain_folds = 0;
  for (int genus = 0; genus <= 3; ++genus)
    for (std::uint64_t seed = 1; seed <= 3; ++seed) {
      SCOPED_TRACE(::testing::Message() << "genus " << genus << " seed " << seed);
      const auto [m, s] = unlike_its_mesh(genus, seed);
      ASSERT_TRUE(s.validity.valid);
      for (auto w : {ParameterizationOptions::Weights::Cotangent, ParameterizationOptions::Weights::Uniform}) {
        ParameterizationOptions po;
        po.weights = w;
        const ParameterizationResult r = parameterize(s, po);
        ASSERT_TRUE(r.report.ok()) << r.report.errors[0].message;
        expect_bijective(s, m, r.param);
        expect_uv_islands(s, r.param);
        for (int q = 0; q < s.graph.num_patches(); ++q)
          (s.graph.patches[q].loops.size() > 1 ? holed_folds : plain_folds) += r.param.initial_folds[q] > 0;
      }
    }
  EXPECT_GT(holed_folds, 0);
  EXPECT_GT(plain_folds, 0);
}

// With untangling switched off (no epsilon updates) the folded patches of such a polycube stay
// folded. Stopping at the first of them gives the same verdict and names that patch alone.
TEST(ParameterizationUntangle, StopsAtTheFirstPatchLeftFolded) {
  ParameterizationOptions all;
  all.untangle.max_outer = 0;
  ParameterizationOptions first = all;
  first.stop_at_first_fold = true;
  const auto [m, s] = unlike_its_mesh(1, 1);
  ASSERT_TRUE(s.validity.valid);
  const Report every = parameterize(s, all).report;
  ASSERT_GE(every.errors.size(), 2u);
  const Report one = parameterize(s, first).report;
  ASSERT_EQ(one.errors.size(), 1u);
  EXPECT_EQ(one.errors[0].code, ErrorCode::SelfIntersection);
  EXPECT_TRUE(std::any_of(every.errors.begin(), every.errors.end(), [&](const Error& e) {
    return e.patches == one.errors[0].patches && e.faces == one.errors[0].faces;
  }));
}

// A set stop flag ends the untangling where it is: a square's centre pushed outside stays there.
TEST(ParameterizationUntangle, GivesUpWhenStopped) {
  RowMatrixX3d P(5, 3);
  P << 0, 0, 0, 1, 0, 0, 1, 1, 0, 0, 1, 0, 0.5, 0.5, 0;
  RowMatrixX3i F(4, 3);
  F << 4, 0, 1, 4, 1, 2, 4, 2, 3, 4, 3, 0;
  const std::vector<char> fixed{1, 1, 1, 1, 0};
  detail::RowMatrixX2d start = P.leftCols(2);
  start.row(4) << 2.0, 0.5;
  const detail::ReferenceTriangles ref = detail::reference_triangles(F, P, 1.0);
  const UntangleOptions o;
  for (bool stop : {true, false}) {
    detail::RowMatrixX2d X = start;
    const std::atomic<bool> flag{stop};
    const int folds = detail::untangle(F, ref, fixed, 1e-12, o, X, &flag);
    EXPECT_EQ(folds > 0, stop);
    EXPECT_EQ(X == start, stop);
  }
}

// A box whose top face carries a bump up to four times as tall as the box: Tutte maps the bump's
// crest onto a small spot of the face. Relaxing spreads it out, stays bijective and moves no
// vertex on a seam; with no iterations it changes nothing.
TEST(ParameterizationRelax, SpreadsOutWhatTutteSqueezes) {
  ParameterizationOptions tutte_only;
  tutte_only.relax.enabled = false;
  ParameterizationOptions no_iterations;
  no_iterations.relax.iterations = 0;
  for (double height : {1.0, 2.0, 4.0}) {
    SCOPED_TRACE(::testing::Message() << "bump height " << height);
    Mesh m = testing::from(testing::box(3000, 3));
    const Eigen::RowVector3d lo = m.V.colwise().minCoeff(), hi = m.V.colwise().maxCoeff();
    const Eigen::RowVector3d extent = hi - lo, centre = 0.5 * (lo + hi);
    for (int v = 0; v < m.V.rows(); ++v) {
      if (m.V(v, 2) < hi[2] - 1e-9 * extent[2]) continue;
      const double r2 = std::pow((m.V(v, 0) - centre[0]) / extent[0], 2) + std::pow((m.V(v, 1) - centre[1]) / extent[1], 2);
      m.V(v, 2) += height * extent[2] * std::exp(-r2 / 0.04);
    }
    const Parameterization tutte = expect_valid_map(m, tutte_only);
    const Parameterization relaxed = expect_valid_map(m);
    EXPECT_GT(tutte.dirichlet_mean, 5.0);  // distorted indeed
    EXPECT_LT(relaxed.dirichlet_mean - 4, 0.5 * (tutte.dirichlet_mean - 4));
    EXPECT_LT(relaxed.area_ratio_mean - 1, 0.5 * (tutte.area_ratio_mean - 1));
    EXPECT_LT(relaxed.area_ratio_max, tutte.area_ratio_max);
    int seam_moved = 0;
    for (int k = 0; k < m.S.rows(); ++k)
      for (int v : {m.S(k, 0), m.S(k, 1)}) seam_moved += tutte.V.row(v) != relaxed.V.row(v);
    EXPECT_EQ(seam_moved, 0);
    EXPECT_GT((relaxed.V - tutte.V).cwiseAbs().maxCoeff(), 1e-3 * extent.norm());
    EXPECT_EQ(expect_valid_map(m, no_iterations).V, tutte.V);
  }
}

TEST(ParameterizationAdversarial, LongThinTriangles) {
  // Anisotropic scaling makes the triangles of four faces 12 times longer than wide; a cubic
  // warp along another axis crowds the triangulation at one end.
  RandomPolycubeOptions o;
  o.seed = 5;
  o.boxes = 1;
  o.target_triangles = 4000;
  o.random_pose = false;
  Mesh m = testing::from(random_polycube(o));
  const Eigen::RowVector3d lo = m.V.colwise().minCoeff(), hi = m.V.colwise().maxCoeff();
  for (int v = 0; v < m.V.rows(); ++v) {
    const double t = (m.V(v, 1) - lo[1]) / (hi[1] - lo[1]);
    m.V(v, 0) *= 12.0;
    m.V(v, 1) = lo[1] + (hi[1] - lo[1]) * t * t * t;
  }
  expect_valid_map(m);
  ParameterizationOptions uniform;
  uniform.weights = ParameterizationOptions::Weights::Uniform;
  expect_valid_map(m, uniform);
}

// Every other edge of every arc replaced by a detour over the apex of a triangle, alternating
// sides: jagged arcs, and triangles with all three corners on one polycube edge.
TEST(ParameterizationAdversarial, ZigZagSeams) {
  const RandomPolycube r = testing::box(3000, 7);
  Mesh m = testing::from(r);
  const LayoutGraphResult g = build_layout_graph(m.V, m.F, m.S);
  ASSERT_TRUE(g.report.ok());
  std::set<std::pair<int, int>> seams;
  for (int s = 0; s < m.S.rows(); ++s) seams.insert(std::minmax(m.S(s, 0), m.S(s, 1)));
  std::vector<char> used(m.V.rows(), 0);
  for (int s = 0; s < m.S.rows(); ++s) used[m.S(s, 0)] = used[m.S(s, 1)] = 1;
  const auto nb = testing::vertex_neighbours(m);
  int detours = 0;
  for (const Arc& arc : g.graph.arcs)
    for (size_t i = 1; i + 2 < arc.vertices.size(); i += 2) {
      const int a = arc.vertices[i], b = arc.vertices[i + 1];
      // Apex of the triangle on one side: a -> b -> c in the patch on the arc's left, else right.
      const bool left = (i / 2) % 2 == 0;
      int c = -1;
      for (int f = 0; f < m.F.rows() && c < 0; ++f)
        for (int k = 0; k < 3; ++k)
          if (m.F(f, k) == (left ? a : b) && m.F(f, (k + 1) % 3) == (left ? b : a)) c = m.F(f, (k + 2) % 3);
      bool clear = !used[c];
      for (int w : nb[c]) clear = clear && (w == a || w == b || !used[w]);
      if (!clear) continue;
      seams.erase(std::minmax(a, b));
      seams.insert(std::minmax(a, c));
      seams.insert(std::minmax(c, b));
      used[c] = 1;
      ++detours;
    }
  m.S.resize(int(seams.size()), 2);
  int k = 0;
  for (const auto& [a, b] : seams) m.S.row(k++) << a, b;
  ASSERT_GT(detours, 20);
  const Parameterization p = expect_valid_map(m);
  // Each detour's triangle lies on one straight edge; its chord is split.
  EXPECT_GE(p.split_vertices, detours);
}

TEST(ParameterizationLarge, PatchOf100KTriangles) {
  RandomPolycubeOptions o;
  o.seed = 2;
  o.boxes = 1;
  o.face_with_hole = true;
  o.target_triangles = 700'000;
  o.smooth = 0.3, o.bend = 0.2;
  const Mesh m = testing::from(random_polycube(o));
  const Solution s = solved(m);
  size_t largest = 0;
  for (const Patch& patch : s.graph.patches) largest = std::max(largest, patch.faces.size());
  EXPECT_GE(largest, 100'000u);
  expect_valid_map(m);
}

TEST(ParameterizationInput, InwardMeshMapsAsTheOutwardOne) {
  // The solution of the inward mesh and that mesh again: the outward mesh's map exactly, its
  // triangles (and so the corner order of the UVs) counter-clockwise from outside.
  const RandomPolycube r = testing::deformed(3, 1);
  const Mesh out = testing::from(r);
  Mesh in = out;
  in.F = testing::reversed_winding(out.F);
  const Solution s = solved(in);
  ASSERT_TRUE(s.graph.reoriented);
  const ParameterizationResult a = parameterize(solved(out));
  const ParameterizationResult b = parameterize(s);
  ASSERT_TRUE(b.report.ok()) << testing::first_message(b.report);
  expect_bijective(s, out, b.param);  // children cover the outward triangles
  expect_uv_islands(s, b.param);
  EXPECT_EQ(b.param.F, a.param.F);
  EXPECT_EQ(b.param.V, a.param.V);
  EXPECT_EQ(b.param.uv, a.param.uv);
  EXPECT_EQ(b.param.parent_face, a.param.parent_face);
}

TEST(ParameterizationInput, NonFiniteVertexIsNamed) {
  Mesh m = cube(true);
  m.V(4, 1) = INFINITY;
  const Report r = parameterize(solve(m.V, m.F, m.S)).report;  // solve()'s error passed on
  ASSERT_EQ(r.errors.size(), 1u);
  EXPECT_EQ(r.errors[0].code, ErrorCode::NonFiniteCoordinate);
  EXPECT_EQ(r.errors[0].vertices, std::vector<int>{4});
}

TEST(ParameterizationInput, FailedOrInvalidSolutionsAreReported) {
  const Mesh m = cube(true);
  const Solution s = solved(m);
  // A Solution not from solve() holds no mesh.
  EXPECT_TRUE(testing::has_code(parameterize(Solution()).report, ErrorCode::InvalidArgument));
  // A polycube with a face squashed to zero width.
  Solution flat = s;
  const int axis = flat.polycube.faces[0].axis;
  for (int q = 0; q < flat.graph.num_patches(); ++q)
    if (flat.polycube.faces[q].axis == axis) flat.embedding.offsets[q] = 0;
  flat.validity = check_validity(flat.graph, flat.embedding.space, flat.embedding.offsets);
  ASSERT_FALSE(flat.validity.valid);
  EXPECT_FALSE(parameterize(flat).report.ok());
  // A failed solve passes its errors on.
  Mesh open = m;
  open.F.conservativeResize(open.F.rows() - 1, 3);
  const Solution failed = solve(open.V, open.F, open.S);
  ASSERT_FALSE(failed.ok());
  EXPECT_TRUE(testing::has_code(parameterize(failed).report, ErrorCode::OpenMesh));
}

}  // namespace
}  // namespace polycube
