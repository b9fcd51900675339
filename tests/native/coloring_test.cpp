#include "polycube/coloring.h"

#include "fixtures.h"

#include <gtest/gtest.h>

#include <set>

using namespace polycube;
using namespace polycube::testing;

namespace {

RandomPolycube polycube_with(std::uint64_t seed, int genus, bool deform) {
  RandomPolycubeOptions o;
  o.seed = seed;
  o.genus = genus;
  o.boxes = 3;
  o.target_triangles = 3000;
  if (deform) o.smooth = 0.3, o.bend = 0.4, o.noise = 0.1;
  return random_polycube(o);
}

}  // namespace

TEST(Coloring, ValidOnAllGeneratedGraphs) {
  for (int genus = 0; genus <= 3; ++genus)
    for (std::uint64_t seed = 1; seed <= 8; ++seed) {
      const RandomPolycube r = polycube_with(seed * 13 + genus, genus, true);
      const LayoutGraph g = build_layout_graph(r.V, r.F, r.seams).graph;
      const ColoringResult c = color_arcs(g, r.V, r.F);
      ASSERT_TRUE(c.report.ok()) << "genus " << genus << " seed " << seed;
      EXPECT_TRUE(check_coloring(g, c.coloring).ok());
      // Alg. 1's alternation: consecutive arcs of a loop have different in-plane axes.
      for (int p = 0; p < g.num_patches(); ++p)
        for (const Loop& loop : g.patches[p].loops)
          for (size_t i = 0; i < loop.arcs.size(); ++i) {
            const int a = c.coloring.arc_axis[loop.arcs[i]];
            const int b = c.coloring.arc_axis[loop.arcs[(i + 1) % loop.arcs.size()]];
            EXPECT_NE(a, b);
            EXPECT_NE(a, c.coloring.patch_axis[p]);
          }
    }
}

// On an exact polycube the labels must be the true face axes up to one permutation, including
// faces that meet the rest only through an inner loop (a box standing on a face), where the
// graph alone allows both in-plane labelings and the normals decide.
TEST(Coloring, MatchesTrueAxesUpToPermutation) {
  int boxes_on_faces = 0;
  for (int genus = 0; genus <= 3; ++genus)
    for (std::uint64_t seed = 1; seed <= 8; ++seed) {
      const RandomPolycube r = polycube_with(seed * 17 + genus, genus, false);
      const LayoutGraph g = build_layout_graph(r.V, r.F, r.seams).graph;
      boxes_on_faces += g.inner_loops > 0;
      const ColoringResult c = color_arcs(g, r.V, r.F);
      ASSERT_TRUE(c.report.ok());
      const RowMatrixX3d N = patch_mean_normals(g, r.V, r.F);
      std::array<int, 3> map = {-1, -1, -1};
      for (int p = 0; p < g.num_patches(); ++p) {
        Eigen::Vector3d local = r.rotation.transpose() * N.row(p).transpose();
        int truth;
        local.cwiseAbs().maxCoeff(&truth);
        int& m = map[c.coloring.patch_axis[p]];
        if (m < 0) m = truth;
        EXPECT_EQ(m, truth) << "patch " << p << " genus " << genus << " seed " << seed;
      }
      EXPECT_EQ(std::set<int>(map.begin(), map.end()).size(), 3u);
    }
  EXPECT_GT(boxes_on_faces, 10);
}

TEST(Coloring, SixPermutationsAreDistinctAndValid) {
  const RandomPolycube r = polycube_with(3, 1, true);
  const LayoutGraph g = build_layout_graph(r.V, r.F, r.seams).graph;
  const Coloring base = color_arcs(g, r.V, r.F).coloring;
  std::set<std::vector<int>> seen;
  for (const auto& perm : axis_permutations()) {
    ColoringOptions o;
    o.permutation = perm;
    const Coloring c = color_arcs(g, r.V, r.F, o).coloring;
    EXPECT_EQ(c.patch_axis, permute(base, perm).patch_axis);
    EXPECT_TRUE(check_coloring(g, c).ok());
    seen.insert(c.patch_axis);
  }
  EXPECT_EQ(seen.size(), 6u);
}

TEST(ColoringErrors, ConflictWhenNoLabelingExists) {
  // A tetrahedron with all edges as seams: every node's three patches pairwise adjacent, four
  // patches, three axes. (On genus 0 even patch valences guarantee a labeling, by Heawood's
  // theorem on the dual triangulation, so a conflict needs odd valences, holes or handles.)
  RowMatrixX3d V(4, 3);
  V << 0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0, 1;
  RowMatrixX3i F(4, 3);
  F << 0, 2, 1, 0, 1, 3, 0, 3, 2, 1, 2, 3;
  RowMatrixX2i S(6, 2);
  S << 0, 1, 0, 2, 0, 3, 1, 2, 1, 3, 2, 3;
  const LayoutGraphResult lg = build_layout_graph(V, F, S);
  ASSERT_TRUE(has_code(lg.report, ErrorCode::OddPatchValence));
  const ColoringResult c = color_arcs(lg.graph, V, F);
  const Error* e = find_code(c.report, ErrorCode::ColoringConflict);
  ASSERT_TRUE(e);
  EXPECT_EQ(e->patches.size(), 3u);
  EXPECT_EQ(e->vertices.size(), 1u);
}

TEST(ColoringErrors, CheckColoringRejectsBadLabels) {
  const RandomPolycube r = polycube_with(4, 0, false);
  const LayoutGraph g = build_layout_graph(r.V, r.F, r.seams).graph;
  Coloring c = color_arcs(g, r.V, r.F).coloring;
  c.arc_axis[0] = c.patch_axis[g.arcs[0].left];
  const Report rep = check_coloring(g, c);
  ASSERT_FALSE(rep.ok());
  EXPECT_EQ(rep.errors[0].code, ErrorCode::ColoringConflict);
}
