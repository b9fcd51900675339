// Polycube: faces, polygons and curvature of embedded random polycubes (exact and deformed,
// genus 0..3, faces with holes), the validity check on valid results, and one negative test per
// kind of degeneracy built by editing the offsets of a valid embedding.
#include "polycube/polycube.h"

#include "detail/face_polygons.h"
#include "fixtures.h"
#include "polycube/embedding.h"

#include <gtest/gtest.h>

#include <set>

namespace polycube {
namespace {

struct Embedded : testing::Staged {
  Embedding embedding;
};

Embedded embedded(const RandomPolycubeOptions& o) {
  Embedded e{testing::staged(random_polycube(o)), {}};
  const EmbeddingResult r = embed(e.graph, e.coloring, e.mesh.V, e.mesh.F);
  EXPECT_TRUE(r.report.ok());
  e.embedding = r.embedding;
  return e;
}

std::vector<RandomPolycubeOptions> sweep() {
  std::vector<RandomPolycubeOptions> all;
  for (int genus = 0; genus <= 3; ++genus)
    for (std::uint64_t seed = 1; seed <= 3; ++seed)
      for (bool deformed : {false, true}) {
        RandomPolycubeOptions o;
        o.seed = seed;
        o.genus = genus;
        o.target_triangles = 2500;
        if (deformed) o.smooth = 0.4, o.noise = 0.2, o.bend = 0.2;
        all.push_back(o);
      }
  return all;
}

// The loop in the face's 2D frame as seen from outside (mirrored when it looks down its axis).
detail::Ring seen_from_outside(const Polycube& pc, const PolycubeFace& f,
                               const std::vector<int>& nodes) {
  detail::Ring ring;
  const int u = (f.axis + 1) % 3, v = (f.axis + 2) % 3;
  for (int n : nodes)
    ring.emplace_back(f.sign > 0 ? pc.nodes(n, u) : pc.nodes(n, v),
                      f.sign > 0 ? pc.nodes(n, v) : pc.nodes(n, u));
  return ring;
}

TEST(PolycubeFaces, OuterLoopFirstPolygonsTileTheFace) {
  for (const RandomPolycubeOptions& o : sweep()) {
    SCOPED_TRACE(::testing::Message() << "genus " << o.genus << " seed " << o.seed);
    const Embedded e = embedded(o);
    const Polycube pc = build_polycube(e.graph, e.embedding.space, e.embedding.offsets);
    ASSERT_EQ(int(pc.faces.size()), e.graph.num_patches());
    const RowMatrixX3d normals = patch_mean_normals(e.graph, e.mesh.V, e.mesh.F);
    for (const PolycubeFace& f : pc.faces) {
      // Orientation agrees with the mesh: the outward normal is the patch's mean normal axis.
      const Eigen::Vector3d n = e.embedding.frame.rotation.transpose() * normals.row(f.patch).transpose();
      EXPECT_GT(f.sign * n[f.axis], 0.5);
      double face_area = 0;
      std::set<int> face_nodes;
      for (size_t k = 0; k < f.loops.size(); ++k) {
        const double a = detail::signed_area(seen_from_outside(pc, f, f.loops[k]));
        EXPECT_TRUE(k == 0 ? a > 0 : a < 0) << "patch " << f.patch << " loop " << k;
        face_area += a;
        face_nodes.insert(f.loops[k].begin(), f.loops[k].end());
      }
      double pieces = 0;
      for (const auto& polygon : f.polygons) {
        const double a = detail::signed_area(seen_from_outside(pc, f, polygon));
        EXPECT_GT(a, 0) << "patch " << f.patch;
        pieces += a;
        EXPECT_EQ(std::set<int>(polygon.begin(), polygon.end()).size(), polygon.size());
        for (int node : polygon) EXPECT_TRUE(face_nodes.count(node));
      }
      EXPECT_NEAR(pieces, face_area, 1e-12 * face_area) << "patch " << f.patch;
    }
  }
}

TEST(PolycubeFaces, HolesAreDecomposedWithoutNewVertices) {
  RandomPolycubeOptions o;
  o.pillars = 4;
  o.random_pose = false;
  o.target_triangles = 6000;
  const Embedded e = embedded(o);
  const Polycube pc = build_polycube(e.graph, e.embedding.space, e.embedding.offsets);
  size_t most = 0;
  for (const PolycubeFace& f : pc.faces) most = std::max(most, f.loops.size());
  EXPECT_EQ(most, 17u);  // the plate: outer loop and 16 pillar footprints
  for (const PolycubeFace& f : pc.faces)
    if (f.loops.size() > 1) EXPECT_GE(f.polygons.size(), f.loops.size());
}

TEST(PolycubeCurvature, GaussBonnetAndPredeterminedCurvature) {
  for (const RandomPolycubeOptions& o : sweep()) {
    SCOPED_TRACE(::testing::Message() << "genus " << o.genus << " seed " << o.seed);
    const Embedded e = embedded(o);
    ASSERT_TRUE(check_validity(e.graph, e.embedding.space, e.embedding.offsets).valid);
    const Polycube pc = build_polycube(e.graph, e.embedding.space, e.embedding.offsets);
    int sum = 0;
    for (int n = 0; n < e.graph.num_nodes(); ++n) {
      EXPECT_TRUE(pc.curvature[n] == 1 || pc.curvature[n] == -1);
      if (pc.predetermined[n] != 0) EXPECT_EQ(pc.curvature[n], pc.predetermined[n]) << n;
      sum += pc.curvature[n];
    }
    EXPECT_EQ(sum, 4 * (2 - 2 * e.graph.genus));
  }
}

TEST(PolycubeCurvature, BoxCornersArePredeterminedConvex) {
  const RandomPolycube box = testing::box();
  const LayoutGraph g = build_layout_graph(box.V, box.F, box.seams).graph;
  EXPECT_EQ(predetermined_curvature(g), std::vector<int>(8, 1));
}

// ---------------------------------------------------------------------------------------------
// Negative tests on a plate with 2 x 2 pillars: the plate's top face H has four holes, each
// bounded by a pillar's four sides.
// ---------------------------------------------------------------------------------------------

struct Plate {
  Embedded e;
  int top = -1;     // H
  int bottom = -1;  // the plate's bottom face
  int axis = 0;     // H's normal
};

Plate plate() {
  RandomPolycubeOptions o;
  o.seed = 4;
  o.pillars = 2;
  o.random_pose = false;
  o.target_triangles = 3000;
  Plate pl{embedded(o)};
  const LayoutGraph& g = pl.e.graph;
  for (int p = 0; p < g.num_patches(); ++p)
    if (pl.top < 0 || g.patches[p].loops.size() > g.patches[pl.top].loops.size()) pl.top = p;
  const ShapeSpace& s = pl.e.embedding.space;
  pl.axis = s.patch_axis[pl.top];
  // The bottom: the parallel face with the largest outer loop other than H.
  const Polycube pc = build_polycube(g, s, pl.e.embedding.offsets);
  double best = 0;
  for (const PolycubeFace& f : pc.faces) {
    if (f.axis != pl.axis || f.patch == pl.top) continue;
    detail::Ring ring;
    for (int n : f.loops[0]) ring.emplace_back(pc.nodes(n, (f.axis + 1) % 3), pc.nodes(n, (f.axis + 2) % 3));
    const double a = std::abs(detail::signed_area(ring));
    if (a > best) best = a, pl.bottom = f.patch;
  }
  return pl;
}

// The pillar sides around hole k of H with normal `axis`.
std::vector<int> hole_sides(const Plate& pl, int k, int axis) {
  std::set<int> sides;
  for (int a : pl.e.graph.patches[pl.top].loops[k].arcs) {
    const Arc& arc = pl.e.graph.arcs[a];
    const int other = arc.left == pl.top ? arc.right : arc.left;
    if (pl.e.embedding.space.patch_axis[other] == axis) sides.insert(other);
  }
  return {sides.begin(), sides.end()};
}

bool has_pair(const Validity& v, int p, int q) {
  const std::pair<int, int> key(std::min(p, q), std::max(p, q));
  return std::find(v.touching_faces.begin(), v.touching_faces.end(), key) != v.touching_faces.end();
}

TEST(PolycubeValidity, ValidEmbeddingHasNoErrors) {
  const Plate pl = plate();
  const Validity v = check_validity(pl.e.graph, pl.e.embedding.space, pl.e.embedding.offsets);
  EXPECT_TRUE(v.valid);
  EXPECT_TRUE(v.report.ok());
}

// The plain box embedded, and the first patch parallel to patch 0 (the opposite side): the two
// offsets the box's negative tests bring together.
struct BoxEmbedding {
  LayoutGraph graph;
  Embedding embedding;
  int parallel = 1;
};

BoxEmbedding box_embedding() {
  const RandomPolycube box = testing::box();
  BoxEmbedding b;
  b.graph = build_layout_graph(box.V, box.F, box.seams).graph;
  b.embedding = embed(b.graph, color_arcs(b.graph, box.V, box.F).coloring, box.V, box.F).embedding;
  while (b.embedding.space.patch_axis[b.parallel] != b.embedding.space.patch_axis[0]) ++b.parallel;
  return b;
}

TEST(PolycubeValidity, CollapsedBoxHasZeroArcs) {
  const BoxEmbedding b = box_embedding();
  Eigen::VectorXd o = b.embedding.offsets;
  const int p = 0, q = b.parallel;
  o[q] = o[p] + 0.001;
  const Validity v = check_validity(b.graph, b.embedding.space, o);
  EXPECT_FALSE(v.valid);
  EXPECT_EQ(v.zero_arcs.size(), 4u);
  const Error* err = testing::find_code(v.report, ErrorCode::ZeroLengthArc);
  ASSERT_NE(err, nullptr);
  EXPECT_EQ(err->arcs.size(), 1u);
  EXPECT_FALSE(err->edges.empty());
}

// An arc at exactly the minimum length (as the QP leaves active constraints), up to round-off,
// is valid; one a hair shorter than the tolerance is not.
TEST(PolycubeValidity, ArcAtTheMinimumLengthIsValid) {
  const BoxEmbedding b = box_embedding();
  Eigen::VectorXd o = b.embedding.offsets;
  const int p = 0, q = b.parallel;
  const double eps = 0.01;
  o[q] = o[p] + eps * (1 - 1e-13) * (o[q] > o[p] ? 1 : -1);
  EXPECT_TRUE(check_validity(b.graph, b.embedding.space, o, {eps}).valid);
  o[q] = o[p] + eps * (1 - 1e-6) * (o[q] > o[p] ? 1 : -1);
  const Validity v = check_validity(b.graph, b.embedding.space, o, {eps});
  EXPECT_FALSE(v.valid);
  EXPECT_EQ(v.zero_arcs.size(), 4u);
}

TEST(PolycubeValidity, PillarThroughTheBottomPenetrates) {
  const Plate pl = plate();
  const ShapeSpace& s = pl.e.embedding.space;
  Eigen::VectorXd o = pl.e.embedding.offsets;
  // Pillar top below the plate's bottom: its sides now cross the bottom face.
  const std::vector<int> sides = hole_sides(pl, 1, (pl.axis + 1) % 3);
  int pillar_top = -1;
  for (int a = 0; a < pl.e.graph.num_arcs(); ++a) {
    const Arc& arc = pl.e.graph.arcs[a];
    for (auto [x, y] : {std::pair{arc.left, arc.right}, std::pair{arc.right, arc.left}})
      if (x == sides[0] && s.patch_axis[y] == pl.axis && y != pl.top) pillar_top = y;
  }
  ASSERT_GE(pillar_top, 0);
  const double down = o[pl.top] > o[pl.bottom] ? -1 : 1;
  o[pillar_top] = o[pl.bottom] + down * 0.5 * std::abs(o[pl.top] - o[pl.bottom]);
  const Validity v = check_validity(pl.e.graph, s, o);
  EXPECT_FALSE(v.valid);
  EXPECT_TRUE(v.zero_arcs.empty());
  EXPECT_TRUE(has_pair(v, sides[0], pl.bottom));
  const Error* err = testing::find_code(v.report, ErrorCode::SelfIntersection);
  ASSERT_NE(err, nullptr);
  EXPECT_EQ(err->patches.size(), 2u);
  EXPECT_FALSE(err->faces.empty());
}

TEST(PolycubeValidity, CoplanarOverlappingFacesTouch) {
  const Plate pl = plate();
  const ShapeSpace& s = pl.e.embedding.space;
  // The two x sides of one pillar: move the far one onto a parallel side of another pillar
  // would need layout knowledge; instead lift the plate's bottom onto its top.
  Eigen::VectorXd o = pl.e.embedding.offsets;
  o[pl.bottom] = o[pl.top];
  const Validity v = check_validity(pl.e.graph, s, o);
  EXPECT_FALSE(v.valid);
  EXPECT_TRUE(has_pair(v, pl.top, pl.bottom));
}

TEST(PolycubeValidity, HoleOutsideItsFaceIsBad) {
  const Plate pl = plate();
  const ShapeSpace& s = pl.e.embedding.space;
  const int u = (pl.axis + 1) % 3;
  Eigen::VectorXd o = pl.e.embedding.offsets;
  double lo = 1e300, hi = -1e300;
  for (int p = 0; p < s.num_patches(); ++p)
    if (s.patch_axis[p] == u) lo = std::min(lo, o[p]), hi = std::max(hi, o[p]);
  for (int side : hole_sides(pl, 1, u)) o[side] += 2 * (hi - lo);
  const Validity v = check_validity(pl.e.graph, s, o);
  EXPECT_FALSE(v.valid);
  EXPECT_NE(std::find(v.bad_faces.begin(), v.bad_faces.end(), pl.top), v.bad_faces.end());
}

TEST(PolycubeValidity, CrossingHolesAreBad) {
  const Plate pl = plate();
  const ShapeSpace& s = pl.e.embedding.space;
  const LayoutGraph& g = pl.e.graph;
  const Eigen::VectorXd& o0 = pl.e.embedding.offsets;
  // Two holes whose footprints overlap in v: slide one along u half-way onto the other.
  for (int axis : {(pl.axis + 1) % 3, (pl.axis + 2) % 3}) {
    const int across = 3 - pl.axis - axis;
    for (size_t i = 1; i < g.patches[pl.top].loops.size(); ++i)
      for (size_t j = 1; j < g.patches[pl.top].loops.size(); ++j) {
        if (i == j) continue;
        const auto si = hole_sides(pl, int(i), axis), sj = hole_sides(pl, int(j), axis);
        const auto ai = hole_sides(pl, int(i), across), aj = hole_sides(pl, int(j), across);
        auto range = [&](const std::vector<int>& ps) {
          return std::minmax(o0[ps[0]], o0[ps[1]]);
        };
        const auto [ilo, ihi] = range(ai);
        const auto [jlo, jhi] = range(aj);
        if (ihi < jlo || jhi < ilo) continue;  // not side by side along `axis`
        const auto [ulo, uhi] = range(si);
        const auto [vlo, vhi] = range(sj);
        Eigen::VectorXd o = o0;
        const double shift = vlo + 0.5 * (vhi - vlo) - uhi;  // i's far side into j's middle
        if (ulo > vlo) continue;  // move the lower one up only
        for (int side : si) o[side] += shift;
        const Validity v = check_validity(g, s, o);
        EXPECT_FALSE(v.valid);
        EXPECT_NE(std::find(v.bad_faces.begin(), v.bad_faces.end(), pl.top), v.bad_faces.end());
        return;
      }
  }
  FAIL() << "no two pillars side by side";
}

}  // namespace
}  // namespace polycube
