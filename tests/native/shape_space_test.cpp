// ShapeSpace: the offset basis against the paper's W system, on hand-built graphs (cube, a box
// standing on a face, a square frame) and on seeded random polycubes of genus 0..3 with holes.
#include "polycube/shape_space.h"

#include "fixtures.h"
#include "split_graph.h"
#include "polycube/random_polycube.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <random>

namespace polycube {
namespace {

// ---------------------------------------------------------------------------------------------
// Hand-built graphs: corners of an axis-aligned polycube and its faces as corner loops
// (outer loop counter-clockwise seen from outside, holes clockwise). Mesh vertex = node id.
// ---------------------------------------------------------------------------------------------

struct HandGraph {
  LayoutGraph graph;
  Coloring coloring;
  RowMatrixX3d corners;
};

int differing_axis(const RowMatrixX3d& X, int a, int b) {
  int axis = -1, count = 0;
  for (int c = 0; c < 3; ++c)
    if (X(a, c) != X(b, c)) axis = c, ++count;
  EXPECT_EQ(count, 1) << "corners " << a << " and " << b << " are not on one axis line";
  return axis;
}

// faces  per patch: its loops as corner ids, outer loop first
HandGraph hand_graph(const RowMatrixX3d& X, const std::vector<std::vector<std::vector<int>>>& faces,
                     int genus) {
  HandGraph h;
  h.corners = X;
  LayoutGraph& g = h.graph;
  const int n = int(X.rows());
  for (int i = 0; i < n; ++i) g.nodes.push_back(i);
  std::map<std::pair<int, int>, int> arc_of;
  std::vector<std::map<int, std::pair<int, int>>> out_in(n);  // node -> patch -> (out, in) arc
  for (int p = 0; p < int(faces.size()); ++p) {
    Patch patch;
    for (const auto& cyc : faces[p]) {
      Loop loop;
      for (size_t i = 0; i < cyc.size(); ++i) {
        const int a = cyc[i], b = cyc[(i + 1) % cyc.size()];
        auto it = arc_of.find({std::min(a, b), std::max(a, b)});
        if (it == arc_of.end()) {
          it = arc_of.emplace(std::make_pair(std::min(a, b), std::max(a, b)), g.num_arcs()).first;
          Arc arc;
          arc.u = std::min(a, b);
          arc.v = std::max(a, b);
          arc.vertices = {arc.u, arc.v};
          g.arcs.push_back(arc);
          h.coloring.arc_axis.push_back(differing_axis(X, a, b));
        }
        const int id = it->second;
        const int dir = g.arcs[id].u == a ? +1 : -1;
        (dir > 0 ? g.arcs[id].left : g.arcs[id].right) = p;
        loop.arcs.push_back(id);
        loop.dirs.push_back(dir);
        loop.nodes.push_back(a);
        out_in[a][p].first = id;
        out_in[b][p].second = id;
      }
      patch.loops.push_back(loop);
    }
    g.inner_loops += int(patch.loops.size()) - 1;
    g.patches.push_back(patch);
    const std::vector<int>& c = faces[p][0];
    int normal = 0;
    for (int ax = 0; ax < 3; ++ax)
      if (X(c[0], ax) == X(c[1], ax) && X(c[1], ax) == X(c[2], ax)) normal = ax;
    h.coloring.patch_axis.push_back(normal);
  }
  // Counter-clockwise around a node: patch i lies between its outgoing arc and its incoming
  // arc, which is the next patch's outgoing arc.
  g.node_arcs.resize(n);
  g.node_patches.resize(n);
  for (int v = 0; v < n; ++v) {
    EXPECT_EQ(out_in[v].size(), 3u) << "node " << v;
    int p = out_in[v].begin()->first;
    for (int i = 0; i < 3; ++i) {
      g.node_patches[v][i] = p;
      g.node_arcs[v][i] = out_in[v][p].first;
      const int next_arc = out_in[v][p].second;
      for (const auto& [q, oi] : out_in[v])
        if (oi.first == next_arc) p = q;
    }
  }
  g.genus = genus;
  return h;
}

RowMatrixX3d corner_matrix(const std::vector<std::array<double, 3>>& pts) {
  RowMatrixX3d X(pts.size(), 3);
  for (size_t i = 0; i < pts.size(); ++i) X.row(i) << pts[i][0], pts[i][1], pts[i][2];
  return X;
}

// Corners of a box, i = x + 2y + 4z bits, and its six faces counter-clockwise from outside.
std::vector<std::array<double, 3>> box_corners(std::array<double, 3> lo, std::array<double, 3> hi) {
  std::vector<std::array<double, 3>> c;
  for (int i = 0; i < 8; ++i)
    c.push_back({i & 1 ? hi[0] : lo[0], i & 2 ? hi[1] : lo[1], i & 4 ? hi[2] : lo[2]});
  return c;
}

std::vector<std::vector<int>> box_faces(int o) {
  return {{o + 0, o + 4, o + 6, o + 2}, {o + 1, o + 3, o + 7, o + 5},   // x = lo, hi
          {o + 0, o + 1, o + 5, o + 4}, {o + 2, o + 6, o + 7, o + 3},   // y = lo, hi
          {o + 0, o + 2, o + 3, o + 1}, {o + 4, o + 5, o + 7, o + 6}};  // z = lo, hi
}

HandGraph hand_cube() {
  std::vector<std::vector<std::vector<int>>> faces;
  for (const auto& f : box_faces(0)) faces.push_back({f});
  return hand_graph(corner_matrix(box_corners({0, 0, 0}, {2, 3, 4})), faces, 0);
}

// A small box standing on the cube's top face: that face gets an inner loop.
HandGraph hand_box_on_cube() {
  auto pts = box_corners({0, 0, 0}, {4, 4, 2});
  const auto top = box_corners({1, 1, 2}, {2, 3, 5});
  pts.insert(pts.end(), top.begin(), top.end());
  std::vector<std::vector<std::vector<int>>> faces;
  const auto base = box_faces(0), small = box_faces(8);
  for (int i = 0; i < 5; ++i) faces.push_back({base[i]});
  faces.push_back({base[5], {8, 10, 11, 9}});  // the box's footprint, clockwise from above
  for (int i = 0; i < 4; ++i) faces.push_back({small[i]});
  faces.push_back({small[5]});
  return hand_graph(corner_matrix(pts), faces, 0);
}

// A square frame (genus 1): top and bottom faces are annuli, so k = 2.
HandGraph hand_frame() {
  auto pts = box_corners({0, 0, 0}, {5, 5, 1});
  const auto in = box_corners({2, 1, 0}, {3, 3, 1});
  pts.insert(pts.end(), in.begin(), in.end());
  const auto o = box_faces(0), i = box_faces(8);
  auto reversed = [](std::vector<int> f) { return std::reverse(f.begin(), f.end()), f; };
  std::vector<std::vector<std::vector<int>>> faces;
  for (int k = 0; k < 4; ++k) faces.push_back({o[k]});
  for (int k = 0; k < 4; ++k) faces.push_back({reversed(i[k])});  // inner walls face inwards
  faces.push_back({o[4], reversed(i[4])});
  faces.push_back({o[5], reversed(i[5])});
  return hand_graph(corner_matrix(pts), faces, 1);
}

// ---------------------------------------------------------------------------------------------
// Random polycubes through the real pipeline
// ---------------------------------------------------------------------------------------------

std::vector<RandomPolycubeOptions> random_cases() {
  std::vector<RandomPolycubeOptions> cases;
  for (int genus = 0; genus <= 3; ++genus)
    for (std::uint64_t seed = 1; seed <= 3; ++seed) {
      RandomPolycubeOptions o;
      o.seed = seed * 7 + std::uint64_t(genus);
      o.genus = genus;
      o.face_with_hole = seed != 1;  // also shapes without holes
      o.boxes = int(seed);
      o.target_triangles = 3000;
      cases.push_back(o);
    }
  RandomPolycubeOptions grid;
  grid.pillars = 3;  // one face with 9 holes
  grid.target_triangles = 6000;
  cases.push_back(grid);
  return cases;
}

// ---------------------------------------------------------------------------------------------
// Checks shared by all graphs
// ---------------------------------------------------------------------------------------------

double max_abs(const Eigen::SparseMatrix<double>& A) {
  double m = 0;
  for (int k = 0; k < A.outerSize(); ++k)
    for (Eigen::SparseMatrix<double>::InnerIterator it(A, k); it; ++it)
      m = std::max(m, std::abs(it.value()));
  return m;
}

void expect_basis_layout(const LayoutGraph& g, const Coloring& c, const ShapeSpace& s) {
  ASSERT_EQ(s.node_patch.rows(), g.num_nodes());
  for (int n = 0; n < g.num_nodes(); ++n)
    for (int a = 0; a < 3; ++a) {
      const int p = s.node_patch(n, a);
      EXPECT_EQ(c.patch_axis[p], a);
      const auto& ps = g.node_patches[n];
      EXPECT_NE(std::find(ps.begin(), ps.end(), p), ps.end());
    }
  EXPECT_EQ(s.dimension(), g.num_patches() - 3);
  for (int a = 0; a < 3; ++a) {
    EXPECT_EQ(c.patch_axis[s.gauge[a]], a);
    for (int p = 0; p < s.gauge[a]; ++p) EXPECT_NE(c.patch_axis[p], a);
    EXPECT_EQ(s.patch_basis[s.gauge[a]], -1);
  }
  EXPECT_TRUE(std::is_sorted(s.free_patches.begin(), s.free_patches.end()));
  for (int i = 0; i < s.dimension(); ++i) EXPECT_EQ(s.patch_basis[s.free_patches[i]], i);
}

// Every arc of G' bounds two disks with opposite directions, disks are closed chains, and
// N' - A' + P' = 2 - 2g.
void expect_split_graph_is_a_surface(const detail::SplitGraph& g, int genus) {
  std::vector<int> plus(g.num_arcs(), 0), minus(g.num_arcs(), 0);
  for (const auto& face : g.faces) {
    ASSERT_FALSE(face.empty());
    for (size_t i = 0; i < face.size(); ++i) {
      const auto& h = face[i];
      const auto& next = face[(i + 1) % face.size()];
      const int end = g.arc_nodes[h.arc][h.dir > 0 ? 1 : 0];
      const int start = g.arc_nodes[next.arc][next.dir > 0 ? 0 : 1];
      EXPECT_EQ(end, start) << "face chain breaks after arc " << h.arc;
      ++(h.dir > 0 ? plus : minus)[h.arc];
    }
  }
  for (int a = 0; a < g.num_arcs(); ++a) {
    EXPECT_EQ(plus[a], 1) << "arc " << a;
    EXPECT_EQ(minus[a], 1) << "arc " << a;
  }
  EXPECT_EQ(g.num_nodes() - g.num_arcs() + g.num_faces(), 2 - 2 * genus);
}

// The paper's system against the offsets: nullity(W) = |P| - 3 = rank(M), W M = 0, Eq. 6.
void expect_w_matches_offsets(const LayoutGraph& g, const Coloring& c, const ShapeSpace& s) {
  const WSystem w = build_w_system(g, c, s);
  const int k = g.inner_loops, P = g.num_patches();
  EXPECT_EQ(w.num_nodes, g.num_nodes() + 2 * k);
  EXPECT_EQ(w.num_arcs, g.num_arcs() + 4 * k);
  EXPECT_EQ(w.num_patches, P + k);
  EXPECT_EQ(w.homology_loops, 2 * g.genus);
  EXPECT_EQ(w.W.cols(), w.num_arcs);
  EXPECT_EQ(w.W.rows(), 2 * w.num_patches + 3 * w.homology_loops);
  EXPECT_EQ(w.offsets_to_lengths.rows(), w.num_arcs);
  EXPECT_EQ(w.offsets_to_lengths.cols(), P);
  EXPECT_EQ(nullity(w.W), P - 3);
  EXPECT_EQ(max_abs(w.W * w.offsets_to_lengths), 0.0);
  EXPECT_EQ(sparse_rank(w.offsets_to_lengths), P - 3);
  // The first #A rows of M are the original arcs' first pieces; unsplit arcs must agree with
  // arc_lengths.
  Eigen::VectorXd offsets = Eigen::VectorXd::LinSpaced(P, 1.0, 2.0 * P);
  const Eigen::VectorXd L = s.arc_lengths(g, offsets);
  const Eigen::VectorXd Lp = w.offsets_to_lengths * offsets;
  const detail::SplitGraph sg = detail::split_inner_loops(g, c, s.node_patch);
  for (int a = 0; a < g.num_arcs(); ++a) {
    if (sg.arc_nodes[a][1] == g.arcs[a].v) EXPECT_DOUBLE_EQ(Lp[a], L[a]) << "arc " << a;
  }
}

void expect_evaluation_consistent(const LayoutGraph& g, const ShapeSpace& s, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-3.0, 3.0);
  Eigen::VectorXd base(s.num_patches()), coef(s.dimension());
  for (auto& x : base) x = u(rng);
  for (auto& x : coef) x = u(rng);
  const Eigen::VectorXd offsets = s.offsets(base, coef);
  const RowMatrixX3d X = s.evaluate(base, coef);
  EXPECT_EQ((X - s.evaluate_offsets(offsets)).cwiseAbs().maxCoeff(), 0.0);
  for (int a = 0; a < 3; ++a) EXPECT_EQ(offsets[s.gauge[a]], base[s.gauge[a]]);
  const Eigen::VectorXd L = s.arc_lengths(g, offsets);
  for (int a = 0; a < g.num_arcs(); ++a) {
    const Eigen::RowVector3d d = X.row(g.arcs[a].v) - X.row(g.arcs[a].u);
    const int axis = s.arc_axis[a];
    EXPECT_DOUBLE_EQ(d[axis], L[a]);
    EXPECT_EQ(d[(axis + 1) % 3], 0.0) << "arc " << a << " is not axis-parallel";
    EXPECT_EQ(d[(axis + 2) % 3], 0.0) << "arc " << a << " is not axis-parallel";
  }
}

void expect_all(const LayoutGraph& g, const Coloring& c) {
  const ShapeSpaceResult r = build_shape_space(g, c);
  EXPECT_TRUE(r.report.ok());
  expect_basis_layout(g, c, r.space);
  expect_evaluation_consistent(g, r.space, 5);
  expect_split_graph_is_a_surface(detail::split_inner_loops(g, c, r.space.node_patch), g.genus);
  expect_w_matches_offsets(g, c, r.space);
}

// ---------------------------------------------------------------------------------------------
// Tests
// ---------------------------------------------------------------------------------------------

TEST(ShapeSpace, HandBuiltGraphs) {
  for (const HandGraph& h : {hand_cube(), hand_box_on_cube(), hand_frame()}) {
    SCOPED_TRACE(::testing::Message() << h.graph.num_patches() << " patches");
    ASSERT_TRUE(h.graph.euler_check());
    expect_all(h.graph, h.coloring);
  }
}

// The true corners lie in the space: one offset per patch reproduces all of them.
TEST(ShapeSpace, HandBuiltCornersAreOffsets) {
  for (const HandGraph& h : {hand_cube(), hand_box_on_cube(), hand_frame()}) {
    const ShapeSpace s = build_shape_space(h.graph, h.coloring).space;
    Eigen::VectorXd offsets(s.num_patches());
    for (int n = 0; n < h.graph.num_nodes(); ++n)
      for (int a = 0; a < 3; ++a) offsets[s.node_patch(n, a)] = h.corners(n, a);
    EXPECT_EQ((s.evaluate_offsets(offsets) - h.corners).cwiseAbs().maxCoeff(), 0.0);
  }
}

TEST(ShapeSpace, RandomPolycubesGenus0To3WithHoles) {
  int with_holes = 0;
  std::array<int, 4> per_genus{};
  for (const RandomPolycubeOptions& o : random_cases()) {
    SCOPED_TRACE(::testing::Message() << "seed " << o.seed << " genus " << o.genus << " pillars "
                                    << o.pillars);
    const testing::Staged p = testing::staged(random_polycube(o));
    ASSERT_EQ(p.graph.num_patches(), p.mesh.patches);
    ASSERT_EQ(p.graph.genus, p.mesh.genus);
    with_holes += p.graph.inner_loops > 0;
    ++per_genus[p.graph.genus];
    expect_all(p.graph, p.coloring);
  }
  EXPECT_GE(with_holes, 8);
  for (int n : per_genus) EXPECT_GE(n, 1);
}

// Undeformed, unposed polycubes: the generator's corners are one offset per patch, up to the
// axis permutation the coloring chose.
TEST(ShapeSpace, RandomPolycubeCornersAreOffsets) {
  for (int genus = 0; genus <= 3; ++genus) {
    RandomPolycubeOptions o;
    o.seed = 40 + std::uint64_t(genus);
    o.genus = genus;
    o.random_pose = false;
    const testing::Staged p = testing::staged(random_polycube(o));
    const ShapeSpace s = build_shape_space(p.graph, p.coloring).space;
    std::map<int, int> corner_of_vertex;
    for (size_t i = 0; i < p.mesh.corner_vertices.size(); ++i)
      corner_of_vertex[p.mesh.corner_vertices[i]] = int(i);
    // The world axis of colour a: the coordinate all corners of an a-normal patch share.
    const int n0 = 0;
    Eigen::VectorXd offsets = Eigen::VectorXd::Constant(s.num_patches(), NAN);
    RowMatrixX3d expected(p.graph.num_nodes(), 3);
    std::array<int, 3> world{-1, -1, -1};
    for (int a = 0; a < 3; ++a) {
      const int p0 = s.node_patch(n0, a);
      for (int w = 0; w < 3; ++w) {
        bool constant = true;
        for (int n = 0; n < p.graph.num_nodes(); ++n)
          if (s.node_patch(n, a) == p0)
            constant &= p.mesh.corners(corner_of_vertex.at(p.graph.nodes[n]), w) ==
                        p.mesh.corners(corner_of_vertex.at(p.graph.nodes[n0]), w);
        if (constant) world[a] = w;
      }
      ASSERT_GE(world[a], 0) << "no world axis for colour " << a;
    }
    for (int n = 0; n < p.graph.num_nodes(); ++n)
      for (int a = 0; a < 3; ++a) {
        const double x = p.mesh.corners(corner_of_vertex.at(p.graph.nodes[n]), world[a]);
        expected(n, a) = x;
        offsets[s.node_patch(n, a)] = x;
      }
    EXPECT_EQ((s.evaluate_offsets(offsets) - expected).cwiseAbs().maxCoeff(), 0.0)
        << "genus " << genus;
  }
}

// An x-arc whose two ends meet the same x-patch can only have length 0.
TEST(ShapeSpace, ReportsForcedZeroArc) {
  HandGraph h = hand_cube();
  LayoutGraph& g = h.graph;
  const int a = 0, axis = h.coloring.arc_axis[a];
  const int u = g.arcs[a].u, v = g.arcs[a].v;
  const ShapeSpace before = build_shape_space(g, h.coloring).space;
  for (int& p : g.node_patches[v])
    if (p == before.node_patch(v, axis)) p = before.node_patch(u, axis);
  g.arcs[a].vertices = {u, 100, v};
  const ShapeSpaceResult r = build_shape_space(g, h.coloring);
  ASSERT_EQ(r.report.errors.size(), 1u);
  const Error& e = r.report.errors[0];
  EXPECT_EQ(e.code, ErrorCode::ForcedZeroArc);
  EXPECT_EQ(e.arcs, std::vector<int>{a});
  EXPECT_EQ(e.vertices, (std::vector<int>{u, 100, v}));
  EXPECT_EQ(e.edges, (std::vector<std::pair<int, int>>{{u, 100}, {100, v}}));
  EXPECT_EQ(e.patches, std::vector<int>{before.node_patch(u, axis)});
}

TEST(ShapeSpace, RejectsWrongSizes) {
  const HandGraph h = hand_cube();
  const ShapeSpace s = build_shape_space(h.graph, h.coloring).space;
  EXPECT_THROW(s.evaluate_offsets(Eigen::VectorXd::Zero(5)), std::logic_error);
  EXPECT_THROW(s.evaluate(Eigen::VectorXd::Zero(6), Eigen::VectorXd::Zero(4)),
               std::logic_error);
  Coloring bad = h.coloring;
  bad.patch_axis[0] = bad.patch_axis[1] = (bad.patch_axis[1] + 1) % 3;
  EXPECT_THROW(build_shape_space(h.graph, bad), std::logic_error);
}

// Rank of products of random sparse factors of known inner dimension.
TEST(ShapeSpace, SparseRankOfLowRankProducts) {
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  auto random_sparse = [&](int rows, int cols) {
    std::vector<Eigen::Triplet<double>> t;
    for (int i = 0; i < rows; ++i)
      for (int j = 0; j < cols; ++j)
        if (rng() % 3 == 0 || i == j) t.emplace_back(i, j, u(rng));
    Eigen::SparseMatrix<double> A(rows, cols);
    A.setFromTriplets(t.begin(), t.end());
    return A;
  };
  for (int r : {1, 5, 17}) {
    const Eigen::SparseMatrix<double> A = random_sparse(40, r) * random_sparse(r, 30);
    EXPECT_EQ(sparse_rank(A), r);
    EXPECT_EQ(sparse_rank(Eigen::SparseMatrix<double>(A.transpose())), r);
    EXPECT_EQ(nullity(A), 30 - r);
  }
  EXPECT_EQ(sparse_rank(Eigen::SparseMatrix<double>(7, 4)), 0);
}

}  // namespace
}  // namespace polycube
