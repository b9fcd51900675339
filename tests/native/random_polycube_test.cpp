// The random polycube is the ground truth of the suite, so these tests recompute its truth
// independently from the mesh and the geometry rather than trusting the generator's counts.
#include "polycube/random_polycube.h"

#include "fixtures.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <numeric>
#include <set>
#include <stdexcept>
#include <utility>
#include <vector>

namespace polycube {
namespace {

using Edge = std::pair<int, int>;

Edge undirected(int a, int b) { return {std::min(a, b), std::max(a, b)}; }

RandomPolycubeOptions options(std::uint64_t seed, int genus) { return testing::generator_options(seed, genus); }

// Every (seed, genus) pair the sweeping tests visit.
std::vector<RandomPolycubeOptions> sweep() {
  std::vector<RandomPolycubeOptions> all;
  for (int genus = 0; genus <= 3; ++genus)
    for (std::uint64_t seed = 1; seed <= 12; ++seed) all.push_back(options(seed, genus));
  return all;
}

Eigen::Vector3d vertex(const RandomPolycube& p, int v) { return p.V.row(v).transpose(); }

Eigen::Vector3d normal(const RandomPolycube& p, int f) {
  const Eigen::Vector3d a = vertex(p, p.F(f, 0)), b = vertex(p, p.F(f, 1));
  return (b - a).cross(vertex(p, p.F(f, 2)) - a);
}

// The triangles at every undirected edge.
std::map<Edge, std::vector<int>> edge_faces(const RandomPolycube& p) {
  std::map<Edge, std::vector<int>> faces;
  for (int f = 0; f < p.F.rows(); ++f)
    for (int k = 0; k < 3; ++k) faces[undirected(p.F(f, k), p.F(f, (k + 1) % 3))].push_back(f);
  return faces;
}

std::set<Edge> seam_set(const RandomPolycube& p) {
  std::set<Edge> s;
  for (int i = 0; i < p.seams.rows(); ++i) s.insert(undirected(p.seams(i, 0), p.seams(i, 1)));
  return s;
}

struct Components {
  std::vector<int> parent;
  explicit Components(int n) : parent(n) { std::iota(parent.begin(), parent.end(), 0); }
  int find(int x) { return parent[x] == x ? x : parent[x] = find(parent[x]); }
  void unite(int a, int b) { parent[find(a)] = find(b); }
  int count() {
    int c = 0;
    for (int i = 0; i < static_cast<int>(parent.size()); ++i) c += find(i) == i;
    return c;
  }
};

// Patch of every triangle: components across non-seam edges.
std::vector<int> patch_of_face(const RandomPolycube& p, int* patches) {
  const std::set<Edge> seams = seam_set(p);
  Components c(static_cast<int>(p.F.rows()));
  for (const auto& [e, faces] : edge_faces(p))
    if (!seams.count(e)) c.unite(faces[0], faces[1]);
  std::vector<int> id(p.F.rows(), -1), root_id(p.F.rows(), -1);
  *patches = 0;
  for (int f = 0; f < p.F.rows(); ++f) {
    int& r = root_id[c.find(f)];
    if (r < 0) r = (*patches)++;
    id[f] = r;
  }
  return id;
}

// Unposed, undeformed positions: p = R^T (world - t) / scale.
Eigen::Vector3d unpose(const RandomPolycube& p, const Eigen::Vector3d& world) {
  return p.rotation.transpose() * (world - p.translation) / p.scale;
}

double mean_edge_length(const RandomPolycube& p) {
  double sum = 0.0;
  const auto faces = edge_faces(p);
  for (const auto& [e, f] : faces) sum += (vertex(p, e.first) - vertex(p, e.second)).norm();
  return sum / faces.size();
}

// ---- Mesh ------------------------------------------------------------------------------

TEST(RandomPolycube, ClosedOrientedManifoldOfRequestedGenus) {
  for (const RandomPolycubeOptions& o : sweep()) {
    SCOPED_TRACE(::testing::Message() << "seed " << o.seed << " genus " << o.genus);
    const RandomPolycube p = random_polycube(o);
    std::map<Edge, int> directed;
    for (int f = 0; f < p.F.rows(); ++f)
      for (int k = 0; k < 3; ++k) ++directed[{p.F(f, k), p.F(f, (k + 1) % 3)}];
    for (const auto& [e, n] : directed) {
      ASSERT_EQ(n, 1) << "half-edge used twice";
      ASSERT_EQ(directed.count({e.second, e.first}), 1u) << "boundary or flipped edge";
    }
    const long long edges = static_cast<long long>(directed.size()) / 2;
    EXPECT_EQ(p.V.rows() - edges + p.F.rows(), 2 - 2 * o.genus);
    EXPECT_EQ(p.genus, o.genus);

    Components c(static_cast<int>(p.V.rows()));
    for (const auto& [e, n] : directed) c.unite(e.first, e.second);
    EXPECT_EQ(c.count(), 1);

    double volume = 0.0;
    for (int f = 0; f < p.F.rows(); ++f)
      volume += vertex(p, p.F(f, 0)).dot(vertex(p, p.F(f, 1)).cross(vertex(p, p.F(f, 2))));
    EXPECT_GT(volume, 0.0);
  }
}

TEST(RandomPolycube, NoDegenerateTriangles) {
  for (const RandomPolycubeOptions& o : sweep()) {
    SCOPED_TRACE(::testing::Message() << "seed " << o.seed << " genus " << o.genus);
    const RandomPolycube p = random_polycube(o);
    const double h = mean_edge_length(p);
    for (int f = 0; f < p.F.rows(); ++f) ASSERT_GT(normal(p, f).norm(), 0.1 * h * h);
  }
}

TEST(RandomPolycube, TriangleCountNearTarget) {
  for (int target : {1000, 4000, 20000}) {
    for (std::uint64_t seed = 1; seed <= 5; ++seed) {
      RandomPolycubeOptions o = options(seed, static_cast<int>(seed % 4));
      o.target_triangles = target;
      EXPECT_NEAR(random_polycube(o).F.rows(), target, 0.1 * target) << "seed " << seed;
      o.pillars = 3;
      EXPECT_NEAR(random_polycube(o).F.rows(), target, 0.1 * target) << "pillars, seed " << seed;
    }
  }
}

// ---- Truth -----------------------------------------------------------------------------

TEST(RandomPolycube, TruthSatisfiesPolycubeIdentities) {
  for (const RandomPolycubeOptions& o : sweep()) {
    SCOPED_TRACE(::testing::Message() << "seed " << o.seed << " genus " << o.genus);
    const RandomPolycube p = random_polycube(o);
    EXPECT_EQ(3 * p.nodes, 2 * p.arcs);
    EXPECT_EQ(p.arcs, 3 * p.patches - 3 * p.inner_loops - 6 + 6 * p.genus);
    EXPECT_EQ(p.nodes, static_cast<int>(p.corner_vertices.size()));
    EXPECT_EQ(p.nodes, p.corners.rows());
    EXPECT_GE(p.nodes, 8);
  }
}

TEST(RandomPolycube, SeamsAreExactlyTheCreases) {
  for (const RandomPolycubeOptions& o : sweep()) {
    SCOPED_TRACE(::testing::Message() << "seed " << o.seed << " genus " << o.genus);
    const RandomPolycube p = random_polycube(o);
    const std::set<Edge> seams = seam_set(p);
    EXPECT_EQ(static_cast<int>(seams.size()), p.seams.rows()) << "a seam listed twice";
    std::set<Edge> creases;
    for (const auto& [e, f] : edge_faces(p))
      if (normal(p, f[0]).normalized().dot(normal(p, f[1]).normalized()) < 0.5)
        creases.insert(e);
    EXPECT_EQ(seams, creases);

    std::vector<int> valence(p.V.rows(), 0);
    for (const Edge& e : seams) ++valence[e.first], ++valence[e.second];
    const std::set<int> corners(p.corner_vertices.begin(), p.corner_vertices.end());
    for (int v = 0; v < p.V.rows(); ++v) {
      if (corners.count(v)) ASSERT_EQ(valence[v], 3) << "corner " << v;
      else ASSERT_TRUE(valence[v] == 0 || valence[v] == 2) << "vertex " << v;
    }
  }
}

// Patches, arcs and inner loops recounted from the seams alone.
TEST(RandomPolycube, TruthMatchesCountsFromSeams) {
  for (const RandomPolycubeOptions& o : sweep()) {
    SCOPED_TRACE(::testing::Message() << "seed " << o.seed << " genus " << o.genus);
    const RandomPolycube p = random_polycube(o);
    int patches = 0;
    const std::vector<int> patch = patch_of_face(p, &patches);
    EXPECT_EQ(patches, p.patches);

    // Boundary loops of each patch: components of its seam edges (loops of one patch never
    // touch, since that would need a corner with four edges).
    const std::set<Edge> seams = seam_set(p);
    std::map<int, std::vector<Edge>> boundary;
    for (const auto& [e, f] : edge_faces(p)) {
      if (!seams.count(e)) continue;
      boundary[patch[f[0]]].push_back(e);
      boundary[patch[f[1]]].push_back(e);
    }
    int inner_loops = 0;
    for (const auto& [id, edges] : boundary) {
      Components c(static_cast<int>(p.V.rows()));
      std::set<int> on_loop;
      for (const Edge& e : edges) c.unite(e.first, e.second), on_loop.insert(e.first);
      std::set<int> loops;
      for (int v : on_loop) loops.insert(c.find(v));
      inner_loops += static_cast<int>(loops.size()) - 1;
    }
    EXPECT_EQ(inner_loops, p.inner_loops);
    EXPECT_EQ(static_cast<int>(boundary.size()), p.patches) << "a patch without boundary";
  }
}

// Arcs walked along the seams between corners: their number, straightness, length.
TEST(RandomPolycube, ArcsAreAxisAlignedAndLong) {
  for (const RandomPolycubeOptions& o : sweep()) {
    SCOPED_TRACE(::testing::Message() << "seed " << o.seed << " genus " << o.genus);
    const RandomPolycube p = random_polycube(o);
    std::vector<std::vector<int>> next(p.V.rows());
    for (int i = 0; i < p.seams.rows(); ++i) {
      next[p.seams(i, 0)].push_back(p.seams(i, 1));
      next[p.seams(i, 1)].push_back(p.seams(i, 0));
    }
    int walks = 0;
    double shortest = 1e300;
    for (int c : p.corner_vertices) {
      for (int first : next[c]) {
        int before = c, at = first;
        const Eigen::Vector3d start = unpose(p, vertex(p, c));
        while (next[at].size() == 2) {
          const Eigen::Vector3d d = unpose(p, vertex(p, at)) - start;
          ASSERT_LT(std::min({std::abs(d.x()) + std::abs(d.y()), std::abs(d.y()) + std::abs(d.z()),
                              std::abs(d.z()) + std::abs(d.x())}), 1e-9) << "arc not straight";
          const int n = next[at][0] == before ? next[at][1] : next[at][0];
          before = at;
          at = n;
        }
        ASSERT_NE(at, c);
        shortest = std::min(shortest, (unpose(p, vertex(p, at)) - start).norm());
        ++walks;
      }
    }
    EXPECT_EQ(walks, 2 * p.arcs);
    EXPECT_GE(shortest, 0.05);  // the unposed polycube has a unit bounding-box diagonal
  }
}

TEST(RandomPolycube, FaceWithHoleWhenRequested) {
  for (std::uint64_t seed = 1; seed <= 30; ++seed) {
    RandomPolycubeOptions o = options(seed, 0);
    o.boxes = static_cast<int>(seed % 4);
    EXPECT_GE(random_polycube(o).inner_loops, 1) << "seed " << seed;
  }
  RandomPolycubeOptions plain = options(3, 0);
  plain.boxes = 0;
  plain.face_with_hole = false;
  const RandomPolycube cuboid = random_polycube(plain);
  EXPECT_EQ(cuboid.patches, 6);
  EXPECT_EQ(cuboid.nodes, 8);
  EXPECT_EQ(cuboid.inner_loops, 0);
}

// ---- Pose, deformation, determinism ---------------------------------------------------

TEST(RandomPolycube, CornersSatisfyPose) {
  for (const RandomPolycubeOptions& o : sweep()) {
    SCOPED_TRACE(::testing::Message() << "seed " << o.seed << " genus " << o.genus);
    const RandomPolycube p = random_polycube(o);
    EXPECT_LT((p.rotation.transpose() * p.rotation - Eigen::Matrix3d::Identity()).norm(), 1e-12);
    EXPECT_NEAR(p.rotation.determinant(), 1.0, 1e-12);
    EXPECT_GE(p.scale, 0.2);
    EXPECT_LE(p.scale, 5.0);
    for (int i = 0; i < p.nodes; ++i)
      EXPECT_LT((p.corners.row(i) - p.V.row(p.corner_vertices[i])).norm(), 1e-12 * p.scale);
    // Unposed, every triangle lies in an axis plane and the box has a unit diagonal.
    Eigen::Vector3d lo = Eigen::Vector3d::Constant(1e300), hi = -lo;
    for (int v = 0; v < p.V.rows(); ++v) {
      lo = lo.cwiseMin(unpose(p, vertex(p, v)));
      hi = hi.cwiseMax(unpose(p, vertex(p, v)));
    }
    EXPECT_NEAR((hi - lo).norm(), 1.0, 1e-9);
    EXPECT_LT((hi + lo).norm(), 1e-9) << "not centred";
    for (int f = 0; f < p.F.rows(); ++f) {
      const Eigen::Vector3d n = (p.rotation.transpose() * normal(p, f)).normalized();
      ASSERT_NEAR(n.cwiseAbs().maxCoeff(), 1.0, 1e-9);
    }
  }
}

TEST(RandomPolycube, WithoutRandomPoseIsIdentity) {
  RandomPolycubeOptions o = options(4, 1);
  o.random_pose = false;
  const RandomPolycube p = random_polycube(o);
  EXPECT_EQ(p.rotation, Eigen::Matrix3d::Identity());
  EXPECT_EQ(p.scale, 1.0);
  EXPECT_EQ(p.translation, Eigen::Vector3d::Zero());
}

// A triangle flips if a deformation step turns it by more than 90 degrees. Steps are
// compared one at a time: smoothing alone turns the triangles at a crease by about 45.
void expect_no_flips(const RandomPolycube& before, const RandomPolycube& after) {
  ASSERT_EQ(before.F, after.F);
  const double h = mean_edge_length(after);
  for (int f = 0; f < after.F.rows(); ++f) {
    ASSERT_GT(normal(after, f).norm(), 0.02 * h * h) << "degenerate triangle " << f;
    ASSERT_GT(normal(after, f).normalized().dot(normal(before, f).normalized()), 0.0)
        << "flipped triangle " << f;
  }
}

TEST(RandomPolycube, DeformationKeepsTrianglesValid) {
  for (int target : {300, 3000}) {
    for (RandomPolycubeOptions o : sweep()) {
      SCOPED_TRACE(::testing::Message() << "seed " << o.seed << " genus " << o.genus << " target "
                                      << target);
      o.target_triangles = target;
      const RandomPolycube exact = random_polycube(o);
      o.smooth = 0.5;
      const RandomPolycube smoothed = random_polycube(o);
      o.bend = 0.6;
      const RandomPolycube bent = random_polycube(o);
      o.noise = 0.2;
      const RandomPolycube noisy = random_polycube(o);
      expect_no_flips(exact, smoothed);
      expect_no_flips(smoothed, bent);
      expect_no_flips(bent, noisy);
      EXPECT_EQ(noisy.seams, exact.seams);
      EXPECT_EQ(noisy.corners, exact.corners) << "corners are posed but not deformed";
      EXPECT_GT((smoothed.V - exact.V).norm(), 1e-3 * exact.scale) << "smoothing did nothing";
      EXPECT_GT((bent.V - smoothed.V).norm(), 1e-3 * exact.scale) << "bending did nothing";
      EXPECT_GT((noisy.V - bent.V).norm(), 1e-3 * exact.scale) << "noise did nothing";
    }
  }
}

TEST(RandomPolycube, EachDeformationAloneKeepsTrianglesValid) {
  for (std::uint64_t seed = 1; seed <= 8; ++seed) {
    const RandomPolycubeOptions base = options(seed, static_cast<int>(seed % 4));
    const RandomPolycube exact = random_polycube(base);
    for (int which = 0; which < 3; ++which) {
      SCOPED_TRACE(::testing::Message() << "seed " << seed << " deformation " << which);
      RandomPolycubeOptions o = base;
      if (which == 0) o.smooth = 0.5;
      if (which == 1) o.bend = 0.6;
      if (which == 2) o.noise = 0.2;
      expect_no_flips(exact, random_polycube(o));
    }
  }
}

TEST(RandomPolycube, Deterministic) {
  RandomPolycubeOptions o = options(7, 2);
  o.smooth = 0.3;
  o.bend = 0.4;
  o.noise = 0.1;
  const RandomPolycube a = random_polycube(o), b = random_polycube(o);
  EXPECT_EQ(a.V, b.V);  // bit-identical
  EXPECT_EQ(a.F, b.F);
  EXPECT_EQ(a.seams, b.seams);
  EXPECT_EQ(a.rotation, b.rotation);
  o.seed = 8;
  const RandomPolycube c = random_polycube(o);
  EXPECT_TRUE(c.V.rows() != a.V.rows() || c.V != a.V) << "seed has no effect";
}

// ---- Pillar grid -----------------------------------------------------------------------

TEST(RandomPolycube, PillarGridCounts) {
  for (int n : {1, 2, 3, 5}) {
    RandomPolycubeOptions o = options(static_cast<std::uint64_t>(n), 2);  // genus is ignored
    o.pillars = n;
    const RandomPolycube p = random_polycube(o);
    SCOPED_TRACE(::testing::Message() << n << "x" << n << " pillars");
    EXPECT_EQ(p.patches, 6 + 5 * n * n);  // plate: 6 faces; pillar: 4 sides and a top
    EXPECT_EQ(p.nodes, 8 + 8 * n * n);
    EXPECT_EQ(p.arcs, 12 + 12 * n * n);
    EXPECT_EQ(p.inner_loops, n * n);  // the plate's top face has one hole per pillar
    EXPECT_EQ(p.genus, 0);
  }
  RandomPolycubeOptions two = options(1, 0);
  two.pillars = 2;
  EXPECT_EQ(random_polycube(two).patches, 26);
}

// ---- Comb ------------------------------------------------------------------------------------

TEST(RandomPolycube, CombCounts) {
  for (int n : {1, 3, 12}) {
    RandomPolycubeOptions o = options(static_cast<std::uint64_t>(n), 2);  // genus is ignored
    o.teeth = n;
    o.tooth = 1e-4;
    const RandomPolycube p = random_polycube(o);
    SCOPED_TRACE(::testing::Message() << n << " teeth");
    // A tooth: two sides, a top and the gap after it (n - 1 gaps); the bar: 5 faces and its
    // top on either side of the teeth.
    EXPECT_EQ(p.patches, 4 * n + 6);
    EXPECT_EQ(p.nodes, 8 + 8 * n);
    EXPECT_EQ(p.arcs, 12 + 12 * n);
    EXPECT_EQ(p.inner_loops, 0);
    EXPECT_EQ(p.genus, 0);
  }
}

TEST(RandomPolycube, PillarGridScalesToTenThousandPatches) {
  RandomPolycubeOptions o = options(1, 0);
  o.pillars = 45;
  o.target_triangles = 1000000;
  const RandomPolycube p = random_polycube(o);
  EXPECT_EQ(p.patches, 10131);
  EXPECT_EQ(p.inner_loops, 2025);
  EXPECT_NEAR(p.F.rows(), 1e6, 1e5);
}

TEST(RandomPolycube, RejectsInvalidOptions) {
  RandomPolycubeOptions o;
  o.genus = 4;
  EXPECT_THROW(random_polycube(o), std::invalid_argument);
  o = RandomPolycubeOptions();
  o.target_triangles = 0;
  EXPECT_THROW(random_polycube(o), std::invalid_argument);
  o = RandomPolycubeOptions();
  o.pillars = -1;
  EXPECT_THROW(random_polycube(o), std::invalid_argument);
  o = RandomPolycubeOptions();
  o.noise = -0.1;
  EXPECT_THROW(random_polycube(o), std::invalid_argument);
  o = RandomPolycubeOptions();
  o.teeth = 1;
  o.tooth = 0.5;
  EXPECT_THROW(random_polycube(o), std::invalid_argument);
}

}  // namespace
}  // namespace polycube
