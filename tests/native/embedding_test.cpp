// Embedding: the per-axis difference-constraint QP on hand-made problems, then the whole stage
// on seeded random polycubes: exact reproduction under random poses, validity under
// deformation, pose invariance, prescribed lengths and flips, infeasibility, the degeneracy
// loop and option validation.
#include "polycube/embedding.h"

#include "detail/difference_qp.h"
#include "fixtures.h"
#include "polycube/polycube.h"
#include "polycube/solve.h"

#include <gtest/gtest.h>

#include <numeric>
#include <random>

namespace polycube {
namespace {

using detail::DifferenceQP;
using detail::DifferenceRow;
using testing::has_code;

// ---------------------------------------------------------------------------------------------
// The QP on hand-made problems
// ---------------------------------------------------------------------------------------------

DifferenceQP qp(std::vector<double> t, std::vector<double> w, std::vector<DifferenceRow> rows) {
  DifferenceQP q;
  q.targets = Eigen::Map<Eigen::VectorXd>(t.data(), Eigen::Index(t.size()));
  q.weights = Eigen::Map<Eigen::VectorXd>(w.data(), Eigen::Index(w.size()));
  q.rows = std::move(rows);
  return q;
}

TEST(EmbeddingQP, FeasibleTargetsAreReturnedExactly) {
  const DifferenceQP q = qp({0.1, 0.7, 0.3}, {1, 2, 3}, {{1, 0, 0.5}, {1, 2, 0.1}});
  const auto s = detail::solve_difference_qp(q);
  EXPECT_TRUE(s.unconstrained);
  EXPECT_EQ(s.x, q.targets);
}

TEST(EmbeddingQP, ActiveChainIsAWeightedMean) {
  // x1 - x0 >= 1 and x2 - x1 >= 1 with targets 0, 0.5, 1: all three move together.
  const DifferenceQP q = qp({0, 0.5, 1}, {1, 2, 3}, {{1, 0, 1.0}, {2, 1, 1.0}});
  const auto s = detail::solve_difference_qp(q);
  EXPECT_TRUE(s.polished);
  const double m = (1 * 0 + 2 * (0.5 - 1) + 3 * (1 - 2)) / 6.0;
  EXPECT_NEAR(s.x[0], m, 1e-14);
  EXPECT_NEAR(s.x[1], m + 1, 1e-14);
  EXPECT_NEAR(s.x[2], m + 2, 1e-14);
}

TEST(EmbeddingQP, EqualitiesAndInactiveRows) {
  // x0 - x1 == 0.25 is forced, x2 - x0 >= -5 stays slack.
  const DifferenceQP q = qp({0, 0, 3}, {1, 1, 1}, {{0, 1, 0.25, true}, {2, 0, -5}});
  const auto s = detail::solve_difference_qp(q);
  EXPECT_TRUE(s.polished);
  EXPECT_NEAR(s.x[0], 0.125, 1e-14);
  EXPECT_NEAR(s.x[1], -0.125, 1e-14);
  EXPECT_NEAR(s.x[2], 3.0, 1e-14);
}

// Random problems: polished optimum is feasible to round-off, no worse than any feasible
// perturbation, and satisfies KKT (checked by comparing against small feasible moves).
TEST(EmbeddingQP, RandomProblemsArePolishedToOptimality) {
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> U(0, 1);
  for (int trial = 0; trial < 20; ++trial) {
    const int n = 30;
    std::vector<double> t(n), w(n);
    for (int k = 0; k < n; ++k) t[k] = U(rng), w[k] = 0.1 + U(rng);
    // A random order with gaps: x[pi(k+1)] - x[pi(k)] >= 0.02 and a few longer jumps.
    std::vector<int> pi(n);
    std::iota(pi.begin(), pi.end(), 0);
    std::shuffle(pi.begin(), pi.end(), rng);
    std::vector<DifferenceRow> rows;
    for (int k = 0; k + 1 < n; ++k) rows.push_back({pi[k + 1], pi[k], 0.02});
    for (int k = 0; k < 10; ++k) {
      const int a = int(U(rng) * (n - 3));
      rows.push_back({pi[a + 3], pi[a], 0.1});
    }
    const DifferenceQP q = qp(t, w, rows);
    ASSERT_TRUE(detail::positive_cycle(n, q.rows).empty());
    const auto s = detail::solve_difference_qp(q);
    EXPECT_TRUE(s.polished);
    EXPECT_LE(detail::max_violation(q.rows, s.x), 1e-12);
    auto energy = [&](const Eigen::VectorXd& x) {
      return (x - q.targets).cwiseAbs2().dot(q.weights);
    };
    // Moving along the feasible direction "shift everything" cannot help at an optimum.
    for (double d : {-1e-6, 1e-6})
      EXPECT_GE(energy(s.x.array() + d), energy(s.x) - 1e-15);
  }
}

TEST(EmbeddingQP, PositiveCycleIsFound) {
  // x1 >= x0 + 1, x2 >= x1 + 1, x0 >= x2 - 1.5: 0.5 around the cycle.
  const std::vector<DifferenceRow> rows = {{1, 0, 1.0}, {2, 1, 1.0}, {0, 2, -1.5}, {2, 0, -9}};
  std::vector<int> cycle = detail::positive_cycle(3, rows);
  std::sort(cycle.begin(), cycle.end());
  EXPECT_EQ(cycle, (std::vector<int>{0, 1, 2}));
}

TEST(EmbeddingQP, EqualityChainsAreNotCycles) {
  std::vector<DifferenceRow> rows;
  const int n = 50;
  for (int k = 0; k + 1 < n; ++k) rows.push_back({k + 1, k, 0.1 * (k % 7) + 0.013, true});
  double sum = 0;
  for (const auto& r : rows) sum += r.lower;
  rows.push_back({n - 1, 0, sum, true});  // consistent, up to round-off
  EXPECT_TRUE(detail::positive_cycle(n, rows).empty());
  rows.back().lower = sum + 1e-6;
  EXPECT_FALSE(detail::positive_cycle(n, rows).empty());
}

// The incremental check against positive_cycle on every prefix: random rows (some equalities,
// many closing cycles) added in groups; a refused group changes nothing, its cycle is one, and
// undo() takes back an accepted one.
TEST(EmbeddingQP, PotentialAgreesWithPositiveCycle) {
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> U(0, 1);
  int refused = 0, accepted = 0;
  for (int trial = 0; trial < 30; ++trial) {
    const int n = 12;
    std::vector<DifferenceRow> rows;
    detail::DifferencePotential potential(n, rows);
    for (int group = 0; group < 15; ++group) {
      std::vector<DifferenceRow> added;
      for (int k = 0, size = 1 + int(U(rng) * 3); k < size; ++k) {
        const int i = int(U(rng) * n), j = (i + 1 + int(U(rng) * (n - 1))) % n;
        added.push_back({i, j, U(rng) - 0.7, U(rng) < 0.1});
      }
      std::vector<DifferenceRow> all = rows;
      all.insert(all.end(), added.begin(), added.end());
      const bool feasible = detail::positive_cycle(n, all).empty();
      std::vector<int> cycle;
      ASSERT_EQ(potential.add(added, &cycle), feasible) << "trial " << trial << " group " << group;
      if (!feasible) {
        ++refused;
        // The rows of the cycle alone have one.
        std::vector<DifferenceRow> only;
        for (int r : cycle) only.push_back(all[r]);
        EXPECT_FALSE(detail::positive_cycle(n, only).empty());
        continue;
      }
      ++accepted;
      if (U(rng) < 0.2) {
        potential.undo();
        continue;
      }
      rows = all;
    }
    // What it holds is what was kept: a row contradicting the last one kept is refused.
    if (!rows.empty()) {
      const DifferenceRow& last = rows.back();
      EXPECT_FALSE(potential.add({{last.j, last.i, -last.lower + 1e-3}}));
    }
  }
  EXPECT_GT(refused, 50);
  EXPECT_GT(accepted, 50);
}

// ---------------------------------------------------------------------------------------------
// The stage on random polycubes
// ---------------------------------------------------------------------------------------------

RandomPolycubeOptions polycube_options(std::uint64_t seed, int genus) {
  return testing::generator_options(seed, genus, 2500);
}

using testing::Staged;
using testing::staged;

using testing::diagonal;

// Max distance of frame.to_world(node) from the generator's corner at the node's vertex.
double corner_error(const RandomPolycube& r, const LayoutGraph& graph, const Embedding& em) {
  const RowMatrixX3d world = em.frame.to_world(em.space.evaluate_offsets(em.offsets));
  double worst = 0;
  int matched = 0;
  for (int n = 0; n < graph.num_nodes(); ++n)
    for (size_t k = 0; k < r.corner_vertices.size(); ++k)
      if (r.corner_vertices[k] == graph.nodes[n]) {
        worst = std::max(worst, (world.row(n) - r.corners.row(k)).norm());
        ++matched;
      }
  EXPECT_EQ(matched, graph.num_nodes());
  return worst;
}

TEST(EmbeddingExact, PosedPolycubesAreReproduced) {
  for (int genus = 0; genus <= 3; ++genus)
    for (std::uint64_t seed = 1; seed <= 4; ++seed) {
      SCOPED_TRACE(::testing::Message() << "genus " << genus << " seed " << seed);
      const RandomPolycube r = random_polycube(polycube_options(seed, genus));
      const Staged s = staged(r);
      for (auto energy : {EmbeddingOptions::Energy::PatchPlanes,
                          EmbeddingOptions::Energy::NodePositions}) {
        EmbeddingOptions o;
        o.energy = energy;
        const EmbeddingResult e = embed(s.graph, s.coloring, r.V, r.F, o);
        ASSERT_TRUE(e.report.ok()) << e.report.errors[0].message;
        EXPECT_LT(corner_error(r, s.graph, e.embedding), 1e-9 * diagonal(r.V));
        EXPECT_LT(e.embedding.energy, 1e-20);
        EXPECT_EQ(e.embedding.rounds, 1);
        EXPECT_TRUE(check_validity(s.graph, e.embedding.space, e.embedding.offsets).valid);
      }
    }
}

// The energy is the area-weighted squared distance of the triangles to their planes, recomputed
// here from the mesh and the offsets alone.
TEST(EmbeddingEnergy, IsTheDistanceOfTheTrianglesToTheirPlanes) {
  RandomPolycubeOptions o = polycube_options(6, 1);
  o.smooth = 0.3;
  o.noise = 0.1;
  const RandomPolycube r = random_polycube(o);
  const Staged s = staged(r);
  const EmbeddingResult e = embed(s.graph, s.coloring, r.V, r.F);
  ASSERT_TRUE(e.report.ok());
  const Embedding& em = e.embedding;
  const RowMatrixX3d local = em.frame.to_local(r.V);
  double expected = 0;
  for (int f = 0; f < r.F.rows(); ++f) {
    const int p = s.graph.face_patch[f], a = em.coloring.patch_axis[p];
    const Eigen::Vector3d A = (local.row(r.F(f, 1)) - local.row(r.F(f, 0)))
                                  .cross(local.row(r.F(f, 2)) - local.row(r.F(f, 0)));
    const double c = (local(r.F(f, 0), a) + local(r.F(f, 1), a) + local(r.F(f, 2), a)) / 3;
    expected += 0.5 * A.norm() * (c - em.offsets[p]) * (c - em.offsets[p]);
  }
  EXPECT_GT(expected, 0);
  EXPECT_NEAR(em.energy, expected, 1e-9 * expected);
}

// embed() called directly works at unit scale too: the mesh times 2^±900 (exact; its squares
// are beyond double's range) gives the same offsets and the frame times 2^±900.
TEST(EmbeddingExact, AnyFiniteScaleGivesTheSamePolycube) {
  const RandomPolycube r = random_polycube(polycube_options(3, 1));
  const Staged s = staged(r);
  const EmbeddingResult plain = embed(s.graph, s.coloring, r.V, r.F);
  ASSERT_TRUE(plain.report.ok());
  for (int k : {900, -900}) {
    SCOPED_TRACE(k);
    const RowMatrixX3d V = r.V.unaryExpr([k](double x) { return std::ldexp(x, k); });
    const EmbeddingResult e = embed(s.graph, s.coloring, V, r.F);
    ASSERT_TRUE(e.report.ok()) << e.report.errors[0].message;
    EXPECT_EQ(e.embedding.offsets, plain.embedding.offsets);
    EXPECT_EQ(e.embedding.frame.rotation, plain.embedding.frame.rotation);
    EXPECT_EQ(e.embedding.frame.scale, std::ldexp(plain.embedding.frame.scale, k));
    EXPECT_EQ(e.embedding.frame.translation,
              plain.embedding.frame.translation.unaryExpr([k](double x) { return std::ldexp(x, k); }));
    EXPECT_TRUE(e.validity.valid);
  }
}

TEST(EmbeddingExact, FrameFollowsWorldAxesWithoutPose) {
  RandomPolycubeOptions o = polycube_options(5, 1);
  o.random_pose = false;
  const RandomPolycube r = random_polycube(o);
  const Staged s = staged(r);
  const EmbeddingResult e = embed(s.graph, s.coloring, r.V, r.F);
  ASSERT_TRUE(e.report.ok());
  EXPECT_LT((e.embedding.frame.rotation - Eigen::Matrix3d::Identity()).norm(), 1e-12);
}

TEST(EmbeddingDeformed, ResultsAreValid) {
  for (int genus = 0; genus <= 3; ++genus)
    for (std::uint64_t seed = 1; seed <= 3; ++seed) {
      SCOPED_TRACE(::testing::Message() << "genus " << genus << " seed " << seed);
      RandomPolycubeOptions o = polycube_options(seed, genus);
      o.smooth = 0.5;
      o.bend = 0.3;
      o.noise = 0.2;
      const RandomPolycube r = random_polycube(o);
      const Staged s = staged(r);
      const EmbeddingResult e = embed(s.graph, s.coloring, r.V, r.F);
      ASSERT_TRUE(e.report.ok()) << e.report.errors[0].message;
      const Validity v = check_validity(s.graph, e.embedding.space, e.embedding.offsets);
      EXPECT_TRUE(v.valid);
      EXPECT_TRUE(v.zero_arcs.empty());
      EXPECT_TRUE(v.touching_faces.empty());
    }
}

// Strongly bent random polycubes: where the plain greedy separation rounds fail (5 of these 72,
// by taking for a second defect of one cause the next best candidate while the first's fix
// was still pending), the rounds that wait for pending fixes embed them.
TEST(EmbeddingDeformed, OneSeparationServesDefectsOfOneCause) {
  for (int genus = 1; genus <= 3; ++genus)
    for (std::uint64_t seed = 1; seed <= 24; ++seed) {
      const RandomPolycube r = random_polycube(testing::generator_options(seed, genus, 3000, 0.3, 0.6, 0.1));
      const Solution s = solve(r.V, r.F, r.seams);
      EXPECT_TRUE(s.ok() && s.validity.valid) << "genus " << genus << " seed " << seed;
    }
}

TEST(EmbeddingFrame, RotatingTheMeshGivesTheSamePolycube) {
  std::mt19937_64 rng(11);
  for (std::uint64_t seed = 1; seed <= 3; ++seed) {
    RandomPolycubeOptions o = polycube_options(seed, int(seed) % 3);
    o.smooth = 0.4;
    o.noise = 0.2;
    const RandomPolycube r = random_polycube(o);
    const Staged s = staged(r);
    const Eigen::Matrix3d Q =
        Eigen::Quaterniond(Eigen::Vector4d::NullaryExpr([&](Eigen::Index) {
                             return std::normal_distribution<double>()(rng);
                           }).normalized())
            .toRotationMatrix();
    const RowMatrixX3d V2 = r.V * Q.transpose();
    for (bool permutations : {false, true}) {
      EmbeddingOptions opt;
      opt.try_permutations = permutations;
      const Embedding a = embed(s.graph, s.coloring, r.V, r.F, opt).embedding;
      const Embedding b = embed(s.graph, s.coloring, V2, r.F, opt).embedding;
      const RowMatrixX3d na = a.space.evaluate_offsets(a.offsets);
      const RowMatrixX3d nb = b.space.evaluate_offsets(b.offsets);
      if (!permutations) EXPECT_LT((na - nb).cwiseAbs().maxCoeff(), 1e-9);
      // In world space the result turns with the mesh, permutation choice or not.
      const RowMatrixX3d wa = a.frame.to_world(na) * Q.transpose();
      EXPECT_LT((wa - b.frame.to_world(nb)).cwiseAbs().maxCoeff(), 1e-9 * diagonal(r.V));
      EXPECT_NEAR(a.energy, b.energy, 1e-12);
    }
  }
}

TEST(EmbeddingLengths, PrescribedLengthsAndFlipsAreMetExactly) {
  RandomPolycubeOptions o = polycube_options(2, 0);
  o.smooth = 0.3;
  const RandomPolycube r = random_polycube(o);
  const Staged s = staged(r);
  const Embedding first = embed(s.graph, s.coloring, r.V, r.F).embedding;
  const Eigen::VectorXd L = first.space.arc_lengths(s.graph, first.offsets);
  EmbeddingOptions opt;
  opt.frame = first.frame;
  opt.permutation = first.permutation;
  const int a = 0, b = s.graph.num_arcs() / 2;
  opt.lengths = {{a, 1.5 * L[a]}, {b, 0.5 * L[b]}};
  const EmbeddingResult e = embed(s.graph, s.coloring, r.V, r.F, opt);
  ASSERT_TRUE(e.report.ok()) << e.report.errors[0].message;
  const Eigen::VectorXd L2 = e.embedding.space.arc_lengths(s.graph, e.embedding.offsets);
  EXPECT_NEAR(L2[a], 1.5 * L[a], 1e-12);
  EXPECT_NEAR(L2[b], 0.5 * L[b], 1e-12);

  // A flip (L = -l) is feasible where no other arc ties the same two patches; the first such
  // flip that embeds validly must come out exact.
  bool flipped = false;
  for (int c = 0; c < s.graph.num_arcs() && !flipped; ++c) {
    EmbeddingOptions flip = opt;
    flip.lengths = {{c, -L[c]}};
    const EmbeddingResult f = embed(s.graph, s.coloring, r.V, r.F, flip);
    if (!f.report.ok()) continue;
    flipped = true;
    EXPECT_NEAR(f.embedding.space.arc_lengths(s.graph, f.embedding.offsets)[c], -L[c], 1e-12);
  }
  EXPECT_TRUE(flipped);
}

TEST(EmbeddingLengths, ContradictoryLengthsAreInfeasible) {
  const RandomPolycube box = testing::box();
  const Staged s = staged(box);
  // Two parallel arcs between the same two patches cannot have different lengths.
  int a = -1, b = -1;
  const ShapeSpace space = build_shape_space(s.graph, s.coloring).space;
  for (int i = 0; i < s.graph.num_arcs() && b < 0; ++i)
    for (int j = i + 1; j < s.graph.num_arcs() && b < 0; ++j) {
      const int x = space.arc_axis[i];
      if (space.arc_axis[j] != x) continue;
      const Arc &ai = s.graph.arcs[i], &aj = s.graph.arcs[j];
      if (space.node_patch(ai.u, x) == space.node_patch(aj.u, x) &&
          space.node_patch(ai.v, x) == space.node_patch(aj.v, x))
        a = i, b = j;
    }
  ASSERT_GE(b, 0);
  EmbeddingOptions opt;
  opt.lengths = {{a, 0.3}, {b, 0.4}};
  const EmbeddingResult e = embed(s.graph, s.coloring, box.V, box.F, opt);
  const Error* err = testing::find_code(e.report, ErrorCode::InfeasibleConstraints);
  ASSERT_NE(err, nullptr);
  EXPECT_NE(std::find(err->arcs.begin(), err->arcs.end(), a), err->arcs.end());
  EXPECT_NE(std::find(err->arcs.begin(), err->arcs.end(), b), err->arcs.end());
  EXPECT_EQ(err->patches.size(), 2u);
}

// Targets that would close an arc of a box: without the length floor it shrinks to
// min_length, with it every arc keeps the floor's fraction of its length on the mesh (here
// straight along its axis, so its length and extent agree).
TEST(EmbeddingLengths, ArcsKeepAFloorOfTheirMeshLength) {
  const RandomPolycube box = testing::box();
  const Staged s = staged(box);
  const Embedding first = embed(s.graph, s.coloring, box.V, box.F).embedding;
  const Eigen::VectorXd L = first.space.arc_lengths(s.graph, first.offsets);
  const int a = 0, axis = first.space.arc_axis[a];
  const Arc& arc = s.graph.arcs[a];
  EmbeddingOptions opt;
  opt.frame = first.frame;
  opt.permutation = first.permutation;
  opt.target_offsets = first.offsets;
  (*opt.target_offsets)[first.space.node_patch(arc.v, axis)] =
      first.offsets[first.space.node_patch(arc.u, axis)];
  ASSERT_GT(opt.length_floor * std::abs(L[a]), 2 * opt.min_length);
  const EmbeddingResult e = embed(s.graph, s.coloring, box.V, box.F, opt);
  ASSERT_TRUE(e.report.ok()) << e.report.errors[0].message;
  const Eigen::VectorXd kept = e.embedding.space.arc_lengths(s.graph, e.embedding.offsets);
  for (int b = 0; b < s.graph.num_arcs(); ++b)
    EXPECT_GE(std::abs(kept[b]), opt.length_floor * std::abs(L[b]) - 1e-9) << "arc " << b;
  EXPECT_NEAR(std::abs(kept[a]), opt.length_floor * std::abs(L[a]), 1e-9);  // the floor is active
  opt.length_floor = 0;
  const EmbeddingResult squeezed = embed(s.graph, s.coloring, box.V, box.F, opt);
  ASSERT_TRUE(squeezed.report.ok());
  EXPECT_NEAR(std::abs(squeezed.embedding.space.arc_lengths(s.graph, squeezed.embedding.offsets)[a]),
              opt.min_length, 1e-9);
}

TEST(EmbeddingOptions, MalformedOptionsAreRejected) {
  const RandomPolycube box = testing::box();
  const Staged s = staged(box);
  std::vector<EmbeddingOptions> bad(19);
  bad[0].min_length = 0;
  bad[1].lengths = {{s.graph.num_arcs(), 1.0}};
  int other = 1;  // a patch of another axis than patch 0
  while (s.coloring.patch_axis[other] == s.coloring.patch_axis[0]) ++other;
  bad[2].separations = {{0, other, 0.1}};
  bad[3].target_offsets = Eigen::VectorXd::Zero(3);
  bad[4].permutation = std::array<int, 3>{0, 0, 1};
  bad[5].sign_tolerance = -1;
  bad[6].length_floor = -1;
  bad[7].min_length_floor = 2 * bad[7].min_length;
  bad[8].feature_fraction = 0;
  bad[9].feature_tolerance = -1;
  bad[10].min_length = INFINITY;  // reached ALGLIB as a non-number
  bad[11].min_length = 1e308;
  bad[12].length_floor = 2;
  bad[13].lengths = {{0, 1e300}};
  bad[14].target_offsets = Eigen::VectorXd::Constant(s.graph.num_patches(), std::nan(""));
  bad[15].separations = {{0, 0, INFINITY}};
  bad[16].frame = Frame{};
  bad[16].frame->scale = 0;
  bad[17].frame = Frame{};
  bad[17].frame->rotation(0, 0) = std::nan("");
  bad[18].frame = Frame{};
  bad[18].frame->rotation = -Eigen::Matrix3d::Identity();  // a reflection
  for (const EmbeddingOptions& o : bad)
    EXPECT_TRUE(has_code(embed(s.graph, s.coloring, box.V, box.F, o).report,
                         ErrorCode::InvalidArgument));
}

// The degeneracy loop: targets that put two facing pillar sides closer than min_length.
TEST(EmbeddingDegeneracy, TouchingFacesAreSeparatedOnTheMeshSide) {
  RandomPolycubeOptions o;
  o.seed = 4;
  o.pillars = 2;
  o.random_pose = false;
  o.target_triangles = 3000;
  const RandomPolycube r = random_polycube(o);
  const Staged s = staged(r);
  const Embedding exact = embed(s.graph, s.coloring, r.V, r.F).embedding;
  const ShapeSpace& space = exact.space;
  const double eps = EmbeddingOptions().min_length;
  const Eigen::VectorXd L0 = space.arc_lengths(s.graph, exact.offsets);
  // Parallel faces with q beyond p: q's target 0.3 eps beyond p's, everything else exact.
  bool found = false;
  for (int p = 0; p < space.num_patches() && !found; ++p)
    for (int q = 0; q < space.num_patches() && !found; ++q) {
      if (p == q || space.patch_axis[p] != space.patch_axis[q]) continue;
      if (exact.offsets[q] <= exact.offsets[p]) continue;
      Eigen::VectorXd t = exact.offsets;
      t[q] = t[p] + 0.3 * eps;
      // Every arc keeps its sign and length, so only the separation can be violated.
      const Eigen::VectorXd L = space.arc_lengths(s.graph, t);
      if (((L.array() * L0.array().sign()) < eps).any()) continue;
      const Validity v = check_validity(s.graph, space, t);
      if (!v.zero_arcs.empty() || !v.bad_faces.empty() || v.touching_faces.size() != 1) continue;
      if (v.touching_faces[0] != std::make_pair(std::min(p, q), std::max(p, q))) continue;
      found = true;
      EmbeddingOptions opt;
      opt.target_offsets = t;
      opt.frame = exact.frame;
      opt.permutation = exact.permutation;
      const EmbeddingResult e = embed(s.graph, s.coloring, r.V, r.F, opt);
      ASSERT_TRUE(e.report.ok()) << e.report.errors[0].message;
      EXPECT_GE(e.embedding.rounds, 2);
      ASSERT_FALSE(e.embedding.separations_added.empty());
      EXPECT_TRUE(check_validity(s.graph, space, e.embedding.offsets).valid);
      // The mesh side is kept: q stays beyond p by at least min_length.
      EXPECT_GE(e.embedding.offsets[q] - e.embedding.offsets[p], eps - 1e-12);
    }
  EXPECT_TRUE(found);
}

// Scattered targets: an exact pillar grid (seed 1) embedded with min_length below its shortest
// arcs, its offsets moved by normal noise of `times` its shortest arc.
constexpr double kGridMinLength = 1e-4;

struct ScatteredGrid {
  RandomPolycube mesh;
  Staged staged;
  Embedding exact;
  Eigen::VectorXd lengths;  // #A the exact arc lengths
};

ScatteredGrid scattered_grid(int pillars, int triangles) {
  RandomPolycubeOptions o;
  o.seed = 1;
  o.pillars = pillars;
  o.target_triangles = triangles;
  ScatteredGrid g{random_polycube(o), {}, {}, {}};
  g.staged = staged(g.mesh);
  EmbeddingOptions opt;
  opt.min_length = kGridMinLength;
  g.exact = embed(g.staged.graph, g.staged.coloring, g.mesh.V, g.mesh.F, opt).embedding;
  EXPECT_LT(corner_error(g.mesh, g.staged.graph, g.exact), 1e-9 * diagonal(g.mesh.V));  // the truth
  g.lengths = g.exact.space.arc_lengths(g.staged.graph, g.exact.offsets);
  return g;
}

// embed() fitting `targets` in the exact embedding's frame and colours.
EmbeddingResult refit(const ScatteredGrid& g, const Eigen::VectorXd& targets, int max_rounds = 16) {
  EmbeddingOptions opt;
  opt.min_length = kGridMinLength;
  opt.target_offsets = targets;
  opt.frame = g.exact.frame;
  opt.permutation = g.exact.permutation;
  opt.max_rounds = max_rounds;
  return embed(g.staged.graph, g.staged.coloring, g.mesh.V, g.mesh.F, opt);
}

Eigen::VectorXd scattered(const ScatteredGrid& g, double times, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> noise(0.0, times * g.lengths.cwiseAbs().minCoeff());
  Eigen::VectorXd targets = g.exact.offsets;
  for (Eigen::Index p = 0; p < targets.size(); ++p) targets[p] += noise(rng);
  return targets;
}

// Nothing wrong comes back: every arc keeps the direction it has on the generator's polycube
// and at least min_length, every separation added holds.
void expect_kept(const ScatteredGrid& g, const Embedding& em) {
  const Eigen::VectorXd L = em.space.arc_lengths(g.staged.graph, em.offsets);
  for (int a = 0; a < g.staged.graph.num_arcs(); ++a) {
    EXPECT_GT(L[a] * g.lengths[a], 0) << "arc " << a;
    EXPECT_GE(std::abs(L[a]), kGridMinLength * (1 - 1e-9)) << "arc " << a;
  }
  for (const Difference& d : em.separations_added)
    EXPECT_GE(em.offsets[d.i] - em.offsets[d.j], d.lower - 1e-12) << d.i << " " << d.j;
}

// The loop over many rounds: targets that scatter the patches of an exact pillar grid by ten
// times its shortest arc, so that faces cross everywhere and each round's separations move
// others into new contacts (4 rounds, 132 separations). The result is valid, every arc keeps
// the direction it has on the generator's polycube and every separation added holds.
TEST(EmbeddingDegeneracy, ScatteredTargetsTakeManyRounds) {
  const ScatteredGrid g = scattered_grid(3, 3000);
  const EmbeddingResult e = refit(g, scattered(g, 10, 1), 64);
  ASSERT_TRUE(e.report.ok()) << e.report.errors[0].message;
  const Embedding& em = e.embedding;
  EXPECT_GE(em.rounds, 4);
  EXPECT_GE(em.separations_added.size(), 100u);
  EXPECT_TRUE(em.arcs_turned.empty());
  EXPECT_TRUE(check_validity(g.staged.graph, em.space, em.offsets, em.validity).valid);
  expect_kept(g, em);
}

// Targets scattered by 3 to 30 shortest arcs order near faces against the graph: a pillar's
// side beyond the side of the plate it stands on, so that its foot leaves the plate's face,
// or the plate's two sides the wrong way round. The plain rounds stop there, every fix left
// contradicting their earlier repairs (17 of these 18 failed); the rounds in which contact
// repairs give way to nesting, and the plate's extremes follow the offsets, go through.
TEST(EmbeddingDegeneracy, HeavilyScatteredTargetsGoThrough) {
  for (int pillars : {2, 3}) {
    const ScatteredGrid g = scattered_grid(pillars, 2000 + 60 * pillars * pillars);
    for (double times : {3.0, 10.0, 30.0})
      for (std::uint64_t seed = 5; seed <= 7; ++seed) {
        SCOPED_TRACE(::testing::Message() << pillars << " pillars, " << times << " arcs, seed " << seed);
        const EmbeddingResult e = refit(g, scattered(g, times, seed));
        ASSERT_TRUE(e.report.ok()) << e.report.errors[0].message;
        EXPECT_TRUE(check_validity(g.staged.graph, e.embedding.space, e.embedding.offsets, e.embedding.validity).valid);
        EXPECT_TRUE(e.validity.valid);
        expect_kept(g, e.embedding);
      }
  }
}

// Why it does not always go through: where the scattered targets order faces as no polycube of
// the graph does, the sides the loop chose from them contradict each other, and the loop stops
// before its last round with no feasible fix left (4 pillars, 30 shortest arcs, seed 6). The
// defects are reported, nothing wrong comes back, and the failure is the sides', not the
// graph's: the exact targets with those separations fail too, without them they embed at once.
// Choosing the sides over again is a search the greedy loop does not do.
TEST(EmbeddingDegeneracy, SidesChosenFromScatteredTargetsCanContradict) {
  const ScatteredGrid g = scattered_grid(4, 2000 + 60 * 16);
  const EmbeddingResult e = refit(g, scattered(g, 30, 6));
  ASSERT_FALSE(e.report.ok());
  EXPECT_TRUE(has_code(e.report, ErrorCode::SelfIntersection));
  EXPECT_FALSE(e.validity.valid);
  EXPECT_LT(e.embedding.rounds, EmbeddingOptions().max_rounds);
  expect_kept(g, e.embedding);

  EmbeddingOptions opt;
  opt.min_length = kGridMinLength;
  opt.target_offsets = g.exact.offsets;
  opt.frame = g.exact.frame;
  opt.permutation = g.exact.permutation;
  opt.separations = e.embedding.separations_added;
  EXPECT_TRUE(has_code(embed(g.staged.graph, g.staged.coloring, g.mesh.V, g.mesh.F, opt).report,
                       ErrorCode::SelfIntersection));
  opt.separations.clear();
  const EmbeddingResult exact = embed(g.staged.graph, g.staged.coloring, g.mesh.V, g.mesh.F, opt);
  EXPECT_TRUE(exact.report.ok());
  EXPECT_EQ(exact.embedding.rounds, 1);
}

// ---------------------------------------------------------------------------------------------
// Features smaller than min_length (EmbeddingOptions::min_length_floor)
// ---------------------------------------------------------------------------------------------

RandomPolycubeOptions comb(std::uint64_t seed, int teeth, double tooth) {
  RandomPolycubeOptions o;
  o.seed = seed;
  o.teeth = teeth;
  o.tooth = tooth;
  o.target_triangles = 3000;
  return o;
}

// Diagonal of the bounding box of the embedded corners, in world units.
double polycube_diagonal(const Embedding& em) {
  return diagonal(em.frame.to_world(em.space.evaluate_offsets(em.offsets)));
}

// Combs whose teeth and gaps are 1e-4 .. 1e-1 of the diagonal come back exactly, not inflated,
// and valid by the embedding's own minimums (by min_length alone their short arcs are zero).
TEST(EmbeddingFeatures, SmallFeaturesOfExactPolycubesAreReproduced) {
  for (double tooth : {1e-4, 1e-3, 1e-2, 1e-1})
    for (std::uint64_t seed = 1; seed <= 2; ++seed) {
      SCOPED_TRACE(::testing::Message() << "tooth " << tooth << " seed " << seed);
      const RandomPolycube r = random_polycube(comb(seed, tooth < 0.1 ? 12 : 3, tooth));
      const Staged s = staged(r);
      const EmbeddingResult e = embed(s.graph, s.coloring, r.V, r.F);
      ASSERT_TRUE(e.report.ok()) << e.report.errors[0].message;
      EXPECT_LT(corner_error(r, s.graph, e.embedding), 1e-9 * diagonal(r.V));
      EXPECT_LT(polycube_diagonal(e.embedding), (1 + 1e-6) * diagonal(r.V));
      EXPECT_EQ(e.embedding.rounds, 1);
      EXPECT_TRUE(e.embedding.separations_added.empty());
      EXPECT_TRUE(check_validity(s.graph, e.embedding.space, e.embedding.offsets, e.embedding.validity).valid);
      if (tooth < 0.01)
        EXPECT_FALSE(check_validity(s.graph, e.embedding.space, e.embedding.offsets).zero_arcs.empty());
    }
}

// The regression: with the absolute minimum (floor = min_length) every tooth and gap grows to
// min_length.
TEST(EmbeddingFeatures, AnAbsoluteMinimumInflatesTheTeeth) {
  const RandomPolycube r = random_polycube(comb(1, 12, 1e-3));
  const Staged s = staged(r);
  EmbeddingOptions o;
  o.min_length_floor = o.min_length;
  const EmbeddingResult e = embed(s.graph, s.coloring, r.V, r.F, o);
  ASSERT_TRUE(e.report.ok()) << e.report.errors[0].message;
  EXPECT_GT(corner_error(r, s.graph, e.embedding), 0.01 * diagonal(r.V));
  const Eigen::VectorXd L = e.embedding.space.arc_lengths(s.graph, e.embedding.offsets);
  EXPECT_GE(L.cwiseAbs().minCoeff(), o.min_length * (1 - 1e-9));
}

// A comb that is not a polycube (its bottom is wavy): the bottom takes min_length as before,
// the teeth and gaps, straight and flat on the mesh, keep their sizes.
TEST(EmbeddingFeatures, SmallFeaturesSurviveACurvedPatch) {
  RandomPolycubeOptions o = comb(2, 12, 1e-3);
  o.random_pose = false;
  RandomPolycube r = random_polycube(o);
  const double bottom = r.V.col(2).minCoeff();
  std::vector<char> on_seam(r.V.rows(), 0);
  for (int k = 0; k < r.seams.rows(); ++k) on_seam[r.seams(k, 0)] = on_seam[r.seams(k, 1)] = 1;
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> wave(-1e-3, 1e-3);
  const double d = diagonal(r.V);
  int moved = 0;
  for (int v = 0; v < r.V.rows(); ++v)
    if (r.V(v, 2) == bottom && !on_seam[v]) r.V(v, 2) += wave(rng) * d, ++moved;
  ASSERT_GT(moved, 10);
  const Staged s = staged(r);
  EmbeddingOptions opt;
  opt.fit_rotation = false;  // the wavy bottom would tilt the fitted axes
  const EmbeddingResult e = embed(s.graph, s.coloring, r.V, r.F, opt);
  ASSERT_TRUE(e.report.ok()) << e.report.errors[0].message;
  const Embedding& em = e.embedding;
  EXPECT_TRUE(check_validity(s.graph, em.space, em.offsets, em.validity).valid);
  const Eigen::VectorXd L = em.space.arc_lengths(s.graph, em.offsets);
  const RowMatrixX3d local = em.frame.to_local(r.V);
  int kept = 0;
  for (int a = 0; a < s.graph.num_arcs(); ++a) {
    const Arc& arc = s.graph.arcs[a];
    const int axis = em.space.arc_axis[a];
    if (axis == 2) continue;  // the vertical arcs end on the bottom or on a tooth
    const double mesh = local(s.graph.nodes[arc.v], axis) - local(s.graph.nodes[arc.u], axis);
    if (std::abs(mesh) > 0.01) continue;
    EXPECT_NEAR(L[a], mesh, 1e-9) << "arc " << a;
    ++kept;
  }
  EXPECT_GT(kept, 40);  // the teeth's and gaps' arcs
}

TEST(EmbeddingSolve, PipelineOnHoledFaces) {
  RandomPolycubeOptions o = polycube_options(9, 2);
  o.face_with_hole = true;
  o.noise = 0.2;
  const RandomPolycube r = random_polycube(o);
  const Solution sol = solve(r.V, r.F, r.seams);
  ASSERT_TRUE(sol.ok()) << sol.report.errors[0].message;
  EXPECT_TRUE(sol.validity.valid);
  EXPECT_EQ(int(sol.polycube.faces.size()), sol.graph.num_patches());
}

TEST(EmbeddingSolve, InwardMeshGivesTheOutwardPolycube) {
  const RandomPolycube r = testing::deformed(5, 1);
  const Solution out = solve(r.V, r.F, r.seams);
  const Solution in = solve(r.V, testing::reversed_winding(r.F), r.seams);
  ASSERT_TRUE(out.ok() && in.ok()) << testing::first_message(in.report);
  EXPECT_FALSE(out.graph.reoriented);
  EXPECT_TRUE(in.graph.reoriented);
  EXPECT_TRUE(in.validity.valid);
  EXPECT_EQ(in.embedding.coloring.patch_axis, out.embedding.coloring.patch_axis);
  EXPECT_EQ(in.embedding.offsets, out.embedding.offsets);
  EXPECT_EQ(in.embedding.frame.rotation, out.embedding.frame.rotation);
  EXPECT_EQ(in.polycube.nodes, out.polycube.nodes);
  for (size_t p = 0; p < out.polycube.faces.size(); ++p)
    EXPECT_EQ(in.polycube.faces[p].sign, out.polycube.faces[p].sign);
}

}  // namespace
}  // namespace polycube
