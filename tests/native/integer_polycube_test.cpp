// IntegerPolycube: on random deformed polycubes of genus 0..3 with holes, at fine and coarse
// cell sizes, the integer offsets satisfy every difference constraint of the embedding exactly
// (arc signs with one cell at least, prescribed lengths in whole cells, separations), the grid
// polycube is valid, and contradictions created by the rounding are reported, not hidden.
#include "polycube/integer_polycube.h"

#include "fixtures.h"

#include <gtest/gtest.h>

#include <cmath>

namespace polycube {
namespace {

using testing::has_code;

// Coarser and noisier than the other tests' meshes: rounding has more to get wrong.
RandomPolycube deformed(std::uint64_t seed, int genus) { return testing::deformed(seed, genus, 2500, 0.2); }

Solution solved(const RandomPolycube& r, const SolveOptions& options = {}) {
  Solution s = solve(r.V, r.F, r.seams, options);
  EXPECT_TRUE(s.ok());
  EXPECT_TRUE(s.validity.valid);
  return s;
}

// Every constraint the embedding had, re-derived here from the solution in whole cells.
void expect_constraints_hold(const Solution& s, const EmbeddingOptions& c, const IntegerPolycube& cube) {
  const ShapeSpace& space = s.embedding.space;
  const Eigen::VectorXd cells = space.arc_lengths(s.graph, cube.offsets.cast<double>());
  std::vector<char> prescribed(s.graph.num_arcs(), 0);
  for (const ArcLength& l : c.lengths) prescribed[l.arc] = 1;
  for (int a = 0; a < s.graph.num_arcs(); ++a) {
    EXPECT_EQ(cells[a], cube.arc_cells[a]);
    EXPECT_GE(std::abs(cells[a]), 1) << "arc " << a;
    if (!prescribed[a]) EXPECT_EQ(cells[a] > 0, s.polycube.arc_lengths[a] > 0) << "arc " << a;
  }
  const Eigen::VectorXi& x = cube.offsets;
  for (const auto* list : {&c.separations, &s.embedding.separations_added})
    for (const Difference& d : *list) EXPECT_GE(cube.size * (x[d.i] - x[d.j]), d.lower - 1e-12);
  for (int n = 0; n < s.graph.num_nodes(); ++n)
    for (int a = 0; a < 3; ++a) {
      EXPECT_EQ(cube.nodes(n, a), x[space.node_patch(n, a)]);
      EXPECT_DOUBLE_EQ(cube.polycube.nodes(n, a), cube.size * cube.nodes(n, a));
    }
  EXPECT_TRUE(cube.validity.valid);
  EXPECT_TRUE(check_validity(s.graph, space, cube.size * x.cast<double>(), {0.5 * cube.size}).valid);
}

TEST(IntegerPolycube, RandomPolycubesAtSeveralSizes) {
  for (int genus = 0; genus <= 3; ++genus)
    for (std::uint64_t seed = 1; seed <= 2; ++seed) {
      const RandomPolycube r = deformed(seed * 7 + genus, genus);
      const Solution s = solved(r);
      for (double size : {0.01, 0.03, 0.08}) {
        SCOPED_TRACE(::testing::Message() << "genus " << genus << " seed " << seed << " size " << size);
        IntegerPolycubeOptions o;
        o.size = size;
        const IntegerPolycubeResult res = integer_polycube(s, o);
        ASSERT_TRUE(res.report.ok()) << res.report.errors[0].message;
        expect_constraints_hold(s, {}, res.cube);
        EXPECT_GT(res.cube.cells, 0);
        // The repair only moves what the rounding broke: close to the solution's offsets.
        const Eigen::VectorXd moved = res.cube.offsets.cast<double>() - res.cube.fractional;
        EXPECT_LT(moved.cwiseAbs().maxCoeff(), 0.5 + s.graph.num_patches()) << moved.transpose();
      }
    }
}

TEST(IntegerPolycube, FeasibleRoundingIsKept) {
  const RandomPolycube r = deformed(3, 1);
  const Solution s = solved(r);
  IntegerPolycubeOptions o;
  o.size = 0.005;  // far below every arc: rounding alone is feasible
  const IntegerPolycubeResult res = integer_polycube(s, o);
  ASSERT_TRUE(res.report.ok());
  EXPECT_EQ(res.cube.moved, 0);
  for (int p = 0; p < s.graph.num_patches(); ++p)
    EXPECT_EQ(res.cube.offsets[p], std::lround(res.cube.fractional[p]));
}

TEST(IntegerPolycube, CoarseCellsAreRepaired) {
  // Cells as large as the shortest arcs: plain rounding collapses some of them.
  int repaired = 0;
  for (std::uint64_t seed = 1; seed <= 6; ++seed) {
    const RandomPolycube r = deformed(seed, int(seed % 3));
    const Solution s = solved(r);
    IntegerPolycubeOptions o;
    o.size = 0.6 * s.polycube.arc_lengths.cwiseAbs().minCoeff() + 0.1;
    const IntegerPolycubeResult res = integer_polycube(s, o);
    ASSERT_TRUE(res.report.ok()) << res.report.errors[0].message;
    expect_constraints_hold(s, {}, res.cube);
    repaired += res.cube.moved > 0;
  }
  EXPECT_GT(repaired, 0);
}

TEST(IntegerPolycube, PrescribedLengthsBecomeWholeCells) {
  const RandomPolycube r = deformed(4, 0);
  const Solution first = solved(r);
  const int arc = 0;
  const double length = first.polycube.arc_lengths[arc], sign = length > 0 ? 1 : -1;
  const double h = std::abs(length) / 6.3;  // the length it has, in 6.3 cells
  SolveOptions options;
  options.embedding.lengths = {{arc, length}};
  const Solution s = solved(r, options);
  IntegerPolycubeOptions o;
  o.size = h;
  const IntegerPolycubeResult res = integer_polycube(s, o);
  ASSERT_TRUE(res.report.ok());
  EXPECT_EQ(res.cube.arc_cells[arc], int(sign) * 6);
  expect_constraints_hold(s, options.embedding, res.cube);
}

TEST(IntegerPolycube, InfeasibleRoundingIsDetected) {
  // Arc length 1.4 cells (rounds to 1) and a separation of 1.2 cells (needs 2) between the same
  // two patches: fine in real numbers, contradictory in whole cells.
  const RandomPolycube r = deformed(5, 1);
  const Solution first = solved(r);
  const int arc = 1;
  const Arc& a = first.graph.arcs[arc];
  const int axis = first.embedding.space.arc_axis[arc];
  int pu = first.embedding.space.node_patch(a.u, axis), pv = first.embedding.space.node_patch(a.v, axis);
  const double length = first.polycube.arc_lengths[arc];
  const double h = std::abs(length) / 1.4;  // the length it has, in 1.4 cells
  SolveOptions options;
  options.embedding.permutation = first.embedding.permutation;  // same patch axes
  options.embedding.lengths = {{arc, length}};
  if (length < 0) std::swap(pu, pv);  // pv is the patch further along the axis
  options.embedding.separations = {{pv, pu, 1.2 * h}};
  const Solution s = solved(r, options);
  ASSERT_TRUE(s.ok());
  IntegerPolycubeOptions o;
  o.size = h;
  const IntegerPolycubeResult res = integer_polycube(s, o);
  ASSERT_TRUE(has_code(res.report, ErrorCode::InfeasibleConstraints));
  const Error& e = res.report.errors[0];
  EXPECT_NE(std::find(e.arcs.begin(), e.arcs.end(), arc), e.arcs.end());
  EXPECT_NE(std::find(e.patches.begin(), e.patches.end(), pu), e.patches.end());
  EXPECT_NE(std::find(e.patches.begin(), e.patches.end(), pv), e.patches.end());
  // Half the cell size resolves it (2.8 cells -> 3 >= 3 = ceil(2.4)).
  o.size = h / 2;
  EXPECT_TRUE(integer_polycube(s, o).report.ok());
}

TEST(IntegerPolycube, CellCountTarget) {
  const RandomPolycube r = deformed(6, 2);
  const Solution s = solved(r);
  for (int target : {300, 2000, 20000}) {
    IntegerPolycubeOptions o;
    o.cells = target;
    const IntegerPolycubeResult res = integer_polycube(s, o);
    ASSERT_TRUE(res.report.ok());
    EXPECT_NEAR(double(res.cube.cells) / target, 1.0, 0.1) << target;
    expect_constraints_hold(s, {}, res.cube);
  }
}

TEST(IntegerPolycube, BadInputIsReported) {
  const RandomPolycube r = deformed(7, 0);
  const Solution s = solved(r);
  IntegerPolycubeOptions o;
  o.size = 0;
  EXPECT_TRUE(has_code(integer_polycube(s, o).report, ErrorCode::InvalidArgument));
  o.size = 0.05;
  // A constraint naming no arc, which solve() would refuse: only an input changed after it.
  Solution renamed = s;
  SolveInput in = *s.input;
  in.options.embedding.lengths = {{s.graph.num_arcs(), 1.0}};
  renamed.input = std::make_shared<const SolveInput>(in);
  EXPECT_TRUE(has_code(integer_polycube(renamed, o).report, ErrorCode::InvalidArgument));
  EXPECT_TRUE(has_code(integer_polycube(Solution(), o).report, ErrorCode::InvalidArgument));
  Solution broken = s;
  broken.validity.valid = false;
  broken.validity.report.add({ErrorCode::SelfIntersection, "x", {}, {}, {}, {}, {}});
  EXPECT_TRUE(has_code(integer_polycube(broken, o).report, ErrorCode::SelfIntersection));
}

}  // namespace
}  // namespace polycube
