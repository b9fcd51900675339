#include "fixtures.h"
#include "polycube/solve.h"

#include <gtest/gtest.h>

#include <cmath>

using namespace polycube;
using namespace polycube::testing;

namespace {

// Every arc side appears in exactly one loop, loops chain node to node, patches alternate.
void expect_consistent(const LayoutGraph& g, const RowMatrixX3i& F) {
  std::vector<int> seen(2 * g.num_arcs(), 0);
  for (int p = 0; p < g.num_patches(); ++p)
    for (const Loop& loop : g.patches[p].loops) {
      ASSERT_EQ(loop.arcs.size(), loop.nodes.size());
      for (size_t i = 0; i < loop.arcs.size(); ++i) {
        const Arc& arc = g.arcs[loop.arcs[i]];
        const int d = loop.dirs[i];
        ++seen[2 * loop.arcs[i] + (d < 0)];
        EXPECT_EQ(d > 0 ? arc.left : arc.right, p);
        EXPECT_EQ(d > 0 ? arc.u : arc.v, loop.nodes[i]);
        EXPECT_EQ(d > 0 ? arc.v : arc.u, loop.nodes[(i + 1) % loop.nodes.size()]);
      }
    }
  for (int c : seen) EXPECT_EQ(c, 1);
  for (int n = 0; n < g.num_nodes(); ++n)
    for (int i = 0; i < 3; ++i) {
      const Arc& arc = g.arcs[g.node_arcs[n][i]];
      EXPECT_TRUE(arc.u == n || arc.v == n);
      EXPECT_EQ(g.node_patches[n][i], arc.u == n ? arc.left : arc.right);
    }
  ASSERT_EQ(g.face_patch.size(), F.rows());
  size_t faces = 0;
  for (int p = 0; p < g.num_patches(); ++p) {
    faces += g.patches[p].faces.size();
    for (int f : g.patches[p].faces) EXPECT_EQ(g.face_patch[f], p);
  }
  EXPECT_EQ(faces, size_t(F.rows()));
}

}  // namespace

TEST(LayoutGraph, CountsMatchGeneratorTruth) {
  for (int genus = 0; genus <= 3; ++genus)
    for (std::uint64_t seed = 1; seed <= 6; ++seed) {
      const RandomPolycube r = deformed(seed * 7 + genus, genus);
      const LayoutGraphResult res = build_layout_graph(r.V, r.F, r.seams);
      ASSERT_TRUE(res.report.ok()) << res.report.errors.front().message;
      const LayoutGraph& g = res.graph;
      SCOPED_TRACE(::testing::Message() << "genus " << genus << " seed " << seed);
      EXPECT_EQ(g.num_nodes(), r.nodes);
      EXPECT_EQ(g.num_arcs(), r.arcs);
      EXPECT_EQ(g.num_patches(), r.patches);
      EXPECT_EQ(g.genus, r.genus);
      EXPECT_EQ(g.inner_loops, r.inner_loops);
      EXPECT_TRUE(g.euler_check());
      std::vector<int> corners = r.corner_vertices, nodes = g.nodes;
      std::sort(corners.begin(), corners.end());
      EXPECT_EQ(nodes, corners);  // nodes are sorted by vertex id
      expect_consistent(g, r.F);
    }
}

TEST(LayoutGraph, FacesWithHolesHaveInnerLoopsAndOuterLoopFirst) {
  RandomPolycubeOptions o;
  o.seed = 5;
  o.face_with_hole = true;
  o.random_pose = true;
  const RandomPolycube r = random_polycube(o);
  const LayoutGraphResult res = build_layout_graph(r.V, r.F, r.seams);
  ASSERT_TRUE(res.report.ok());
  ASSERT_GT(res.graph.inner_loops, 0);
  // The outer loop of a face with a hole encloses the most area along the patch normal.
  const RowMatrixX3d normals = patch_mean_normals(res.graph, r.V, r.F);
  for (int p = 0; p < res.graph.num_patches(); ++p) {
    const auto& loops = res.graph.patches[p].loops;
    if (loops.size() < 2) continue;
    auto area = [&](const Loop& l) {
      Eigen::Vector3d A = Eigen::Vector3d::Zero();
      for (size_t i = 0; i < l.nodes.size(); ++i) {
        const Eigen::Vector3d a = r.V.row(res.graph.nodes[l.nodes[i]]);
        const Eigen::Vector3d b = r.V.row(res.graph.nodes[l.nodes[(i + 1) % l.nodes.size()]]);
        A += a.cross(b);
      }
      return A.dot(normals.row(p).transpose());
    };
    EXPECT_GT(area(loops[0]), 0);
    for (size_t l = 1; l < loops.size(); ++l) EXPECT_LT(area(loops[l]), 0);
  }
}

TEST(LayoutGraph, SeamOrderAndDirectionDoNotMatter) {
  const RandomPolycube r = deformed(11, 1);
  RowMatrixX2i S = r.seams.colwise().reverse();
  S = S.rowwise().reverse().eval();
  const LayoutGraph a = build_layout_graph(r.V, r.F, r.seams).graph;
  const LayoutGraph b = build_layout_graph(r.V, r.F, S).graph;
  ASSERT_EQ(a.num_arcs(), b.num_arcs());
  for (int i = 0; i < a.num_arcs(); ++i) EXPECT_EQ(a.arcs[i].vertices, b.arcs[i].vertices);
  EXPECT_EQ(a.face_patch, b.face_patch);
}

TEST(LayoutGraph, InwardSurfaceGetsTheOutwardGraph) {
  const RandomPolycube r = deformed(13, 1);
  const LayoutGraphResult out = build_layout_graph(r.V, r.F, r.seams);
  const LayoutGraphResult in = build_layout_graph(r.V, reversed_winding(r.F), r.seams);
  ASSERT_TRUE(out.report.ok()) << first_message(out.report);
  ASSERT_TRUE(in.report.ok()) << first_message(in.report);
  EXPECT_FALSE(out.graph.reoriented);
  EXPECT_TRUE(in.graph.reoriented);
  const LayoutGraph &a = out.graph, &b = in.graph;
  EXPECT_EQ(b.nodes, a.nodes);
  EXPECT_EQ(b.face_patch, a.face_patch);
  EXPECT_EQ(b.node_arcs, a.node_arcs);  // counter-clockwise seen from outside, as before
  EXPECT_EQ(b.node_patches, a.node_patches);
  ASSERT_EQ(b.num_arcs(), a.num_arcs());
  for (int i = 0; i < a.num_arcs(); ++i) {
    EXPECT_EQ(b.arcs[i].vertices, a.arcs[i].vertices);
    EXPECT_EQ(std::make_pair(b.arcs[i].left, b.arcs[i].right), std::make_pair(a.arcs[i].left, a.arcs[i].right));
  }
  ASSERT_EQ(b.num_patches(), a.num_patches());
  for (int p = 0; p < a.num_patches(); ++p) {
    ASSERT_EQ(b.patches[p].loops.size(), a.patches[p].loops.size());
    for (size_t l = 0; l < a.patches[p].loops.size(); ++l) {
      EXPECT_EQ(b.patches[p].loops[l].arcs, a.patches[p].loops[l].arcs);
      EXPECT_EQ(b.patches[p].loops[l].dirs, a.patches[p].loops[l].dirs);
    }
  }
  EXPECT_EQ(outward_faces(r.V, reversed_winding(r.F)), r.F);
  EXPECT_EQ(outward_faces(r.V, r.F), r.F);  // idempotent
}

// ---- Negative tests: one per error code, checking the code and the offending elements ----

TEST(LayoutGraphErrors, EmptyMesh) {
  const LayoutGraphResult r = build_layout_graph(RowMatrixX3d(0, 3), RowMatrixX3i(0, 3), RowMatrixX2i(0, 2));
  ASSERT_EQ(r.report.errors.size(), 1u);
  EXPECT_EQ(r.report.errors[0].code, ErrorCode::EmptyMesh);
}

TEST(LayoutGraphErrors, IndexOutOfRange) {
  Mesh m = from(box());
  m.F(4, 1) = int(m.V.rows()) + 3;
  m.S(2, 0) = -1;
  const Report r = build_layout_graph(m.V, m.F, m.S).report;
  int found = 0;
  for (const Error& e : r.errors) {
    ASSERT_EQ(e.code, ErrorCode::IndexOutOfRange);
    if (!e.faces.empty()) {
      EXPECT_EQ(e.faces, std::vector<int>{4});
      ++found;
    }
    if (!e.edges.empty()) {
      EXPECT_EQ(e.edges[0].first, -1);
      ++found;
    }
  }
  EXPECT_EQ(found, 2);
}

TEST(LayoutGraphErrors, NonFiniteCoordinate) {
  Mesh m = from(box());
  m.V(7, 2) = std::nan("");
  m.V(9, 0) = INFINITY;
  const Report r = build_layout_graph(m.V, m.F, m.S).report;
  const Error* e = find_code(r, ErrorCode::NonFiniteCoordinate);
  ASSERT_TRUE(e);
  EXPECT_EQ(e->vertices, (std::vector<int>{7, 9}));
  EXPECT_NE(e->message.find(": 7, 9 (vertex 7 is at "), std::string::npos) << e->message;
  EXPECT_NE(e->message.find("nan)"), std::string::npos) << e->message;
}

TEST(LayoutGraphErrors, CoordinateRange) {
  Mesh m = from(box());
  // Any scale is fine (the stages work at unit scale): the same graph.
  for (double scale : {1e-300, 1e-20, 1e12, 1e100, 1e300}) {
    const LayoutGraphResult r = build_layout_graph(RowMatrixX3d(m.V * scale), m.F, m.S);
    EXPECT_TRUE(r.report.ok()) << scale << ": " << (r.report.errors.empty() ? "" : r.report.errors[0].message);
    EXPECT_EQ(r.graph.num_patches(), build_layout_graph(m.V, m.F, m.S).graph.num_patches());
  }
  // An extent no double holds.
  RowMatrixX3d huge = m.V.rowwise() - m.V.colwise().mean();
  huge = huge / huge.cwiseAbs().maxCoeff() * 1.7e308;
  const Report beyond = build_layout_graph(huge, m.F, m.S).report;
  const Error* e = find_code(beyond, ErrorCode::CoordinateRange);
  ASSERT_TRUE(e);
  EXPECT_NE(e->message.find("scale it down"), std::string::npos) << e->message;
  // A tiny part far from the origin: its digits could not tell the vertices apart.
  RowMatrixX3d far = m.V * 1e-6;
  far.col(0).array() += 1e6;
  const Report flat = build_layout_graph(far, m.F, m.S).report;
  e = find_code(flat, ErrorCode::CoordinateRange);
  ASSERT_TRUE(e);
  EXPECT_NE(e->message.find("move it to the origin"), std::string::npos) << e->message;
  // All at one point.
  EXPECT_TRUE(find_code(build_layout_graph(RowMatrixX3d::Zero(m.V.rows(), 3), m.F, m.S).report,
                        ErrorCode::CoordinateRange));
}

// Loose vertices (far away, too) are ignored and named: the same genus, the same graph, the
// same frame as without them.
TEST(LayoutGraph, UnreferencedVerticesAreIgnoredAndNamed) {
  Mesh m = from(random_polycube(RandomPolycubeOptions{}));
  const int nv = int(m.V.rows());
  RowMatrixX3d V(nv + 2, 3);
  V << m.V, 1e3, 1e3, 1e3, -5, 0, 0;
  const LayoutGraphResult with = build_layout_graph(V, m.F, m.S), without = build_layout_graph(m.V, m.F, m.S);
  ASSERT_TRUE(with.report.ok()) << with.report.errors[0].message;
  EXPECT_EQ(with.graph.unreferenced, (std::vector<int>{nv, nv + 1}));
  EXPECT_TRUE(without.graph.unreferenced.empty());
  EXPECT_EQ(with.graph.genus, without.graph.genus);
  EXPECT_EQ(with.graph.num_patches(), without.graph.num_patches());
  const Solution a = solve(V, m.F, m.S), b = solve(m.V, m.F, m.S);
  ASSERT_TRUE(a.ok() && b.ok());
  EXPECT_EQ(a.embedding.frame.scale, b.embedding.frame.scale);
  EXPECT_EQ(a.polycube.nodes, b.polycube.nodes);
}

TEST(LayoutGraphErrors, DegenerateTriangle) {
  Mesh m = from(box());
  const int f = 10;
  m.V.row(m.F(f, 2)) = 0.5 * (m.V.row(m.F(f, 0)) + m.V.row(m.F(f, 1)));
  const Report r = build_layout_graph(m.V, m.F, m.S).report;
  const Error* e = find_code(r, ErrorCode::DegenerateTriangle);
  ASSERT_TRUE(e);
  EXPECT_NE(std::find(e->faces.begin(), e->faces.end(), f), e->faces.end());
}

TEST(LayoutGraphErrors, OpenMesh) {
  Mesh m = from(box());
  const Eigen::RowVector3i removed = m.F.row(0);
  m.F.row(0) = m.F.row(m.F.rows() - 1);
  m.F.conservativeResize(m.F.rows() - 1, 3);
  const Report r = build_layout_graph(m.V, m.F, m.S).report;
  const Error* e = find_code(r, ErrorCode::OpenMesh);
  ASSERT_TRUE(e);
  ASSERT_EQ(e->edges.size(), 3u);
  for (const auto& [a, b] : e->edges) {
    EXPECT_TRUE((removed.array() == a).any());
    EXPECT_TRUE((removed.array() == b).any());
  }
}

TEST(LayoutGraphErrors, NonManifoldEdge) {
  Mesh m = from(box());
  // A fin: one more triangle on edge (F(0,0), F(0,1)), closed by its own flipped twin.
  const int a = m.F(0, 0), b = m.F(0, 1), c = int(m.V.rows());
  m.V.conservativeResize(c + 1, 3);
  m.V.row(c) = m.V.row(a) + Eigen::RowVector3d(0.3, 0.2, 0.1);
  m.F.conservativeResize(m.F.rows() + 2, 3);
  m.F.row(m.F.rows() - 2) << a, b, c;
  m.F.row(m.F.rows() - 1) << b, a, c;
  const Report r = build_layout_graph(m.V, m.F, m.S).report;
  const Error* e = find_code(r, ErrorCode::NonManifoldEdge);
  ASSERT_TRUE(e);
  ASSERT_EQ(e->edges.size(), 1u);
  EXPECT_EQ(std::minmax(e->edges[0].first, e->edges[0].second), std::minmax(a, b));
}

TEST(LayoutGraphErrors, NonManifoldVertexAndComponents) {
  // A box and its point reflection through one of its corners share only that vertex: it has
  // two fans of triangles, and the faces form two components.
  const RandomPolycube b = box(500);
  Mesh m = from(b);
  const Eigen::Index nv = m.V.rows(), nf = m.F.rows();
  const int glue = b.corner_vertices[0];
  m.V.conservativeResize(2 * nv, 3);
  m.F.conservativeResize(2 * nf, 3);
  for (Eigen::Index v = 0; v < nv; ++v) m.V.row(nv + v) = 2.0 * b.V.row(glue) - b.V.row(v);
  for (Eigen::Index f = 0; f < nf; ++f)
    for (int i = 0; i < 3; ++i) {
      const int v = b.F(f, 2 - i);  // a reflection flips orientation: reverse the winding
      m.F(nf + f, i) = v == glue ? glue : int(nv + v);
    }
  const Report r = build_layout_graph(m.V, m.F, m.S).report;
  const Error* e = find_code(r, ErrorCode::NonManifoldVertex);
  ASSERT_TRUE(e);
  EXPECT_EQ(e->vertices, std::vector<int>{glue});
  EXPECT_NE(e->message.find(": " + std::to_string(glue)), std::string::npos) << e->message;
  const Error* c = find_code(r, ErrorCode::MultipleComponents);
  ASSERT_TRUE(c);
  EXPECT_EQ(c->faces.size(), size_t(nf));
}

TEST(LayoutGraphErrors, PinchedVertexOfOneSurface) {
  // Two opposite corners of a box made one vertex: one connected surface, every edge in two
  // triangles, but the merged vertex has two fans.
  const RandomPolycube b = box(500);
  Mesh m = from(b);
  const int keep = b.corner_vertices[0];
  int far = keep;
  for (int c : b.corner_vertices)
    if ((m.V.row(c) - m.V.row(keep)).norm() > (m.V.row(far) - m.V.row(keep)).norm()) far = c;
  m.F = (m.F.array() == far).select(keep, m.F);
  m.S.resize(0, 2);
  const Report r = build_layout_graph(m.V, m.F, m.S).report;
  ASSERT_FALSE(r.errors.empty());
  EXPECT_EQ(r.errors[0].code, ErrorCode::NonManifoldVertex) << r.errors[0].message;
  EXPECT_EQ(r.errors[0].vertices, std::vector<int>{keep});
  EXPECT_FALSE(has_code(r, ErrorCode::MultipleComponents));
  EXPECT_FALSE(has_code(r, ErrorCode::NonManifoldEdge));
}

TEST(LayoutGraphErrors, MultipleComponents) {
  const RandomPolycube b = box(400);
  Mesh m = from(b);
  const Eigen::Index nv = m.V.rows(), nf = m.F.rows();
  m.V.conservativeResize(2 * nv, 3);
  m.V.bottomRows(nv) = b.V.rowwise() + Eigen::RowVector3d(10, 0, 0);
  m.F.conservativeResize(2 * nf, 3);
  m.F.bottomRows(nf) = b.F.array() + int(nv);
  const Report r = build_layout_graph(m.V, m.F, m.S).report;
  ASSERT_EQ(r.errors.size(), 1u);
  EXPECT_EQ(r.errors[0].code, ErrorCode::MultipleComponents);
  EXPECT_EQ(r.errors[0].faces.size(), size_t(nf));
}

TEST(LayoutGraphErrors, InconsistentOrientation) {
  Mesh m = from(box());
  std::swap(m.F(5, 0), m.F(5, 1));
  const Report r = build_layout_graph(m.V, m.F, m.S).report;
  const Error* e = find_code(r, ErrorCode::InconsistentOrientation);
  ASSERT_TRUE(e);
  EXPECT_EQ(e->edges.size(), 3u);
  EXPECT_EQ(e->faces, std::vector<int>{5});  // the flipped one, not its neighbours
  EXPECT_NE(e->message.find("triangles 5;"), std::string::npos) << e->message;
}

TEST(LayoutGraphErrors, InconsistentOrientationNamesAFlippedRegion) {
  // A whole side of the box wound the other way (under half the triangles): its triangles
  // are named, and the edges around it.
  Mesh m = from(box());
  const LayoutGraph g = build_layout_graph(m.V, m.F, m.S).graph;
  const std::vector<int>& side = g.patches[2].faces;
  for (int f : side) std::swap(m.F(f, 1), m.F(f, 2));
  const Report r = build_layout_graph(m.V, m.F, m.S).report;
  ASSERT_EQ(r.errors.size(), 1u);
  EXPECT_EQ(r.errors[0].code, ErrorCode::InconsistentOrientation);
  EXPECT_EQ(r.errors[0].faces, side);
  size_t boundary = 0;
  for (int a : g.patches[2].loops[0].arcs) boundary += g.arcs[a].vertices.size() - 1;
  EXPECT_EQ(r.errors[0].edges.size(), boundary);
}

TEST(LayoutGraphErrors, SeamNotMeshEdge) {
  const RandomPolycube b = box();
  Mesh m = from(b);
  add_seams(m, {b.corner_vertices[0], b.corner_vertices[7]});
  const Report r = build_layout_graph(m.V, m.F, m.S).report;
  const Error* e = find_code(r, ErrorCode::SeamNotMeshEdge);
  ASSERT_TRUE(e);
  ASSERT_EQ(e->edges.size(), 1u);
  EXPECT_EQ(e->edges[0], std::make_pair(b.corner_vertices[0], b.corner_vertices[7]));
}

TEST(LayoutGraphErrors, SeamEndsAndCrossings) {
  const RandomPolycube b = box();
  Mesh m = from(b);
  const auto deg = seam_degree(m);
  // A dangling seam from a node into the patch: the node gets 4 seam edges, the tip 1.
  const int node = b.corner_vertices[0];
  const std::vector<int> path = edge_path(m, node, [&](int v) { return deg[v] == 0; },
                                          [&](int v) { return deg[v] == 0; });
  ASSERT_EQ(path.size(), 2u);
  add_seams(m, path);
  const Report r = build_layout_graph(m.V, m.F, m.S).report;
  std::vector<int> bad;
  for (const Error& e : r.errors) {
    EXPECT_EQ(e.code, ErrorCode::BadSeamValence);
    bad.insert(bad.end(), e.vertices.begin(), e.vertices.end());
  }
  std::sort(bad.begin(), bad.end());
  EXPECT_EQ(bad, (std::vector<int>{std::min(node, path[1]), std::max(node, path[1])}));
}

TEST(LayoutGraphErrors, SeamLoopWithoutNode) {
  Mesh m = from(box(4000));
  const int c = interior_vertex(m);
  ASSERT_GE(c, 0);
  // The link of an interior vertex: a closed seam loop meeting no other seam.
  std::vector<int> ring = vertex_link(m, c);
  ring.push_back(ring.front());
  add_seams(m, ring);
  const Report r = build_layout_graph(m.V, m.F, m.S).report;
  ASSERT_EQ(r.errors.size(), 1u);
  EXPECT_EQ(r.errors[0].code, ErrorCode::SeamLoopWithoutNode);
  EXPECT_EQ(r.errors[0].edges.size(), ring.size() - 1);
}

TEST(LayoutGraphErrors, SelfLoopAndSameSideArcs) {
  // A lollipop: a seam ring inside a patch, tied by a seam path to an arc. The ring is an arc
  // from its node back to itself; the path has the outer patch on both of its sides.
  Mesh m = from(box(4000));
  const int c = interior_vertex(m);
  ASSERT_GE(c, 0);
  std::vector<int> ring = vertex_link(m, c);
  const auto deg = seam_degree(m);
  std::set<int> on_ring(ring.begin(), ring.end());
  on_ring.insert(c);
  const std::vector<int> stick = edge_path(
      m, ring[0], [&](int v) { return deg[v] == 0 && !on_ring.count(v); },
      [&](int v) { return deg[v] == 2; });
  ASSERT_GE(stick.size(), 2u);
  ring.push_back(ring.front());
  add_seams(m, ring);
  add_seams(m, stick);
  const Report r = build_layout_graph(m.V, m.F, m.S).report;
  const Error* loop = find_code(r, ErrorCode::SelfLoopArc);
  ASSERT_TRUE(loop);
  EXPECT_EQ(loop->vertices, std::vector<int>{ring[0]});
  EXPECT_EQ(loop->edges.size(), ring.size() - 1);
  const Error* same = find_code(r, ErrorCode::SameSideArc);
  ASSERT_TRUE(same);
  EXPECT_EQ(same->edges.size(), stick.size() - 1);
}

TEST(LayoutGraphErrors, OddPatchValence) {
  // A seam across a corner of a face joins two adjacent arcs: both halves of the face get an
  // odd number of corners, and so do the two faces across the split arcs.
  const RandomPolycube b = box(4000);
  Mesh m = from(b);
  const auto deg = seam_degree(m);
  const LayoutGraph g = build_layout_graph(m.V, m.F, m.S).graph;
  const Loop& loop = g.patches[0].loops[0];
  auto middle = [&](int arc) { const auto& vs = g.arcs[arc].vertices; return vs[vs.size() / 2]; };
  const int start = middle(loop.arcs[0]), goal = middle(loop.arcs[1]);
  std::set<int> patch_vertices;
  for (int f : g.patches[0].faces)
    for (int i = 0; i < 3; ++i) patch_vertices.insert(m.F(f, i));
  const std::vector<int> path = edge_path(
      m, start, [&](int v) { return deg[v] == 0 && patch_vertices.count(v); },
      [&](int v) { return v == goal; });
  ASSERT_GE(path.size(), 3u);
  add_seams(m, path);
  const Report r = build_layout_graph(m.V, m.F, m.S).report;
  int odd = 0;
  for (const Error& e : r.errors) {
    EXPECT_EQ(e.code, ErrorCode::OddPatchValence);
    EXPECT_EQ(e.patches.size(), 1u);
    ++odd;
  }
  EXPECT_EQ(odd, 4);
}

TEST(LayoutGraphErrors, TooFewPatches) {
  Mesh m = from(box());
  m.S.resize(0, 2);
  const Report r = build_layout_graph(m.V, m.F, m.S).report;
  ASSERT_EQ(r.errors.size(), 1u);
  EXPECT_EQ(r.errors[0].code, ErrorCode::TooFewPatches);
}

TEST(LayoutGraphErrors, PatchWithHandle) {
  RandomPolycubeOptions o;
  o.genus = 1;
  o.boxes = 0;
  o.face_with_hole = false;
  Mesh m = from(random_polycube(o));
  m.S.resize(0, 2);
  const Report r = build_layout_graph(m.V, m.F, m.S).report;
  const Error* e = find_code(r, ErrorCode::PatchWithHandle);
  ASSERT_TRUE(e);
  EXPECT_EQ(e->patches, std::vector<int>{0});
  EXPECT_EQ(e->faces.size(), size_t(m.F.rows()));
}

TEST(LayoutGraphErrors, ErrorListIsCapped) {
  Mesh m = from(box());
  LayoutGraphOptions opt;
  opt.max_errors = 1;
  m.V(0, 0) = std::nan("");
  m.F(0, 0) = -4;
  const Report r = build_layout_graph(m.V, m.F, m.S, opt).report;
  EXPECT_EQ(r.errors.size(), 1u);
  EXPECT_EQ(r.omitted, 1);
}
