// Proposal: recovery of the generator's graph, orientation, locked seams, detail, one test mesh
// per repair rule, and the real closed meshes of Debian's libcgal-demo (table on stdout).
#include "fixtures.h"

#include "polycube/obj_io.h"
#include "polycube/parameterization.h"
#include "polycube/proposal.h"
#include "polycube/quad_mesh.h"
#include "polycube/solve.h"
#include "proposal/proposal_internal.h"

#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <memory>
#include <optional>
#include <set>
#include <sstream>
#include <utility>

namespace polycube {
namespace {

using EdgeSet = std::set<std::pair<int, int>>;

EdgeSet edge_set(const RowMatrixX2i& S) {
  EdgeSet out;
  for (int s = 0; s < S.rows(); ++s)
    out.emplace(std::min(S(s, 0), S(s, 1)), std::max(S(s, 0), S(s, 1)));
  return out;
}

RandomPolycube generated(std::uint64_t seed, bool deform) {
  RandomPolycubeOptions o;
  o.seed = seed;
  o.genus = int(seed % 4);
  if (deform) o.smooth = 0.3, o.bend = 0.3, o.noise = 0.1;
  return random_polycube(o);
}

// ---------------------------------------------------------------------------------------------
// Generator truth
// ---------------------------------------------------------------------------------------------

TEST(Proposal, RecoversExactPolycubes) {
  for (std::uint64_t seed = 1; seed <= 8; ++seed) {
    const RandomPolycube r = generated(seed, false);
    const Proposal p = propose_layout(r.V, r.F);
    ASSERT_TRUE(p.valid) << "seed " << seed;
    EXPECT_EQ(p.charts, r.patches) << "seed " << seed;
    EXPECT_EQ(p.corners, r.nodes) << "seed " << seed;
    EXPECT_EQ(edge_set(p.seams), edge_set(r.seams)) << "seed " << seed;
  }
}

TEST(Proposal, RecoversMildlyDeformedPolycubes) {
  int same = 0;
  for (std::uint64_t seed = 1; seed <= 8; ++seed) {
    const RandomPolycube r = generated(seed, true);
    const Proposal p = propose_layout(r.V, r.F);
    ASSERT_TRUE(p.valid) << "seed " << seed;
    EXPECT_EQ(p.charts, r.patches) << "seed " << seed;
    EXPECT_EQ(p.corners, r.nodes) << "seed " << seed;
    const EdgeSet got = edge_set(p.seams), truth = edge_set(r.seams);
    same += got == truth;
    size_t common = 0;
    for (const auto& e : got) common += truth.count(e);
    EXPECT_GE(double(common), 0.95 * double(truth.size())) << "seed " << seed;
  }
  EXPECT_GE(same, 6);  // a rounded crease may put a few seam edges one triangle off
}

TEST(Proposal, PipelineSolvesTheProposal) {
  for (std::uint64_t seed : {1, 2, 5}) {
    const RandomPolycube r = generated(seed, true);
    const Proposal p = propose_layout(r.V, r.F);
    ASSERT_TRUE(p.valid);
    const Solution s = solve(r.V, r.F, p.seams);
    ASSERT_TRUE(s.ok()) << "seed " << seed;
    EXPECT_TRUE(s.validity.valid) << "seed " << seed;
    EXPECT_EQ(s.graph.num_patches(), r.patches);
  }
}

// ---------------------------------------------------------------------------------------------
// Orientation, options, input errors
// ---------------------------------------------------------------------------------------------

// In the proposal's frame the generator's polycube is axis-aligned: R * pose rotation is a
// signed permutation.
TEST(Proposal, FindsTheAxisAlignedOrientation) {
  for (std::uint64_t seed : {3, 4, 9}) {
    const RandomPolycube r = generated(seed, false);
    const Proposal p = propose_layout(r.V, r.F);
    const Eigen::Matrix3d M = p.rotation * r.rotation;
    for (int i = 0; i < 3; ++i) EXPECT_NEAR(M.row(i).cwiseAbs().maxCoeff(), 1.0, 1e-6);
    EXPECT_NEAR((p.rotation * p.rotation.transpose() - Eigen::Matrix3d::Identity()).norm(), 0, 1e-9);
  }
}

TEST(Proposal, UsesTheGivenRotation) {
  const RandomPolycube r = testing::box(2000);
  ProposalOptions o;
  o.rotation = Eigen::Matrix3d::Identity();
  const Proposal p = propose_layout(r.V, r.F, o);
  EXPECT_TRUE(p.rotation.isIdentity());
  EXPECT_TRUE(p.valid);
  EXPECT_EQ(p.charts, 6);
  EXPECT_EQ(p.corners, 8);
  // Labels follow the frame: on the unposed box every triangle's label is its normal.
  const RowMatrixX3d A = triangle_area_vectors(r.V, r.F);
  for (int f = 0; f < r.F.rows(); ++f)
    ASSERT_GT(A.row(f).normalized().dot(label_direction(p.labels[f]).transpose()), 0.99);
}

TEST(Proposal, KeepsLockedSeams) {
  const RandomPolycube r = generated(6, true);
  ProposalOptions o;
  o.locked_seams = r.seams.topRows(r.seams.rows() / 2);
  const Proposal p = propose_layout(r.V, r.F, o);
  ASSERT_TRUE(p.valid);
  const EdgeSet got = edge_set(p.seams);
  for (const auto& e : edge_set(o.locked_seams)) ASSERT_TRUE(got.count(e));
}

// A chain the user marked across the middle of a face (a box's top) ends inside a chart at
// both ends: extended to the chart's boundary, it cuts the chart, one side takes another label,
// and the chain stays a seam of a valid layout.
TEST(Proposal, KeepsLockedChainsThatEndInsideAChart) {
  const RandomPolycube r = testing::box(3000);
  const double top = r.V.col(2).maxCoeff();
  const Eigen::RowVector3d centre = 0.5 * (r.V.colwise().minCoeff() + r.V.colwise().maxCoeff());
  std::vector<std::set<int>> adj(r.V.rows());
  for (int f = 0; f < r.F.rows(); ++f)
    for (int k = 0; k < 3; ++k) adj[r.F(f, k)].insert(r.F(f, (k + 1) % 3)), adj[r.F(f, (k + 1) % 3)].insert(r.F(f, k));
  int v = -1;  // the top vertex nearest the top's centre, then six steps along +x on the top
  for (int u = 0; u < r.V.rows(); ++u)
    if (std::abs(r.V(u, 2) - top) < 1e-9 &&
        (v < 0 || (r.V.row(u) - centre).head<2>().norm() < (r.V.row(v) - centre).head<2>().norm()))
      v = u;
  ProposalOptions o;
  o.locked_seams.resize(6, 2);
  for (int k = 0; k < 6; ++k) {
    int next = -1;
    for (int u : adj[v])
      if (std::abs(r.V(u, 2) - top) < 1e-9 && (next < 0 || r.V(u, 0) > r.V(next, 0))) next = u;
    o.locked_seams.row(k) << v, next;
    v = next;
  }
  const Proposal p = propose_layout(r.V, r.F, o);
  ASSERT_TRUE(p.valid) << testing::first_message(p.report);
  EXPECT_GT(p.repairs.count("dangling_seam"), 0u);
  const EdgeSet got = edge_set(p.seams);
  for (const auto& e : edge_set(o.locked_seams)) EXPECT_TRUE(got.count(e));
  // A boundary between charts of two labels, not a slit in one.
  std::map<std::pair<int, int>, std::vector<int>> edge_faces;
  for (int f = 0; f < r.F.rows(); ++f)
    for (int k = 0; k < 3; ++k)
      edge_faces[std::minmax(r.F(f, k), r.F(f, (k + 1) % 3))].push_back(f);
  for (int k = 0; k < o.locked_seams.rows(); ++k) {
    const std::vector<int>& fs = edge_faces[std::minmax(o.locked_seams(k, 0), o.locked_seams(k, 1))];
    ASSERT_EQ(fs.size(), 2u);
    EXPECT_NE(p.labels[fs[0]], p.labels[fs[1]]) << "chain edge " << k;
  }
}

TEST(Proposal, InwardMeshGetsTheOutwardProposal) {
  const RandomPolycube r = generated(2, true);
  const Proposal out = propose_layout(r.V, r.F);
  const Proposal in = propose_layout(r.V, testing::reversed_winding(r.F));
  ASSERT_TRUE(out.maps);
  EXPECT_FALSE(out.reoriented);
  EXPECT_TRUE(in.reoriented);
  EXPECT_TRUE(in.maps);
  EXPECT_EQ(in.labels, out.labels);  // labels are by outward normal
  EXPECT_EQ(in.seams, out.seams);
  EXPECT_EQ(in.rotation, out.rotation);
}

TEST(Proposal, BadMeshComesBackAsErrors) {
  RandomPolycube r = testing::box(500);
  r.F.conservativeResize(r.F.rows() - 1, 3);
  const Proposal p = propose_layout(r.V, r.F);
  EXPECT_FALSE(p.valid);
  EXPECT_TRUE(testing::has_code(p.report, ErrorCode::OpenMesh));
  EXPECT_EQ(p.seams.rows(), 0);
}

// Locked seams out of range or off the mesh's edges, and options out of range, are errors
// before any labeling (an index of 2e9 was looked up in the topology and crashed).
TEST(Proposal, BadLockedSeamsAndOptionsAreErrors) {
  const RandomPolycube r = testing::box(500);
  ProposalOptions o;
  o.locked_seams.resize(1, 2);
  o.locked_seams << 1, 2000000000;
  EXPECT_TRUE(testing::has_code(propose_layout(r.V, r.F, o).report, ErrorCode::IndexOutOfRange));
  o.locked_seams << -1, 2;
  EXPECT_TRUE(testing::has_code(propose_layout(r.V, r.F, o).report, ErrorCode::IndexOutOfRange));
  int a = 0, b = 1;  // a vertex pair that is no edge of the mesh
  for (b = 1; b < r.V.rows(); ++b) {
    bool edge = false;
    for (int f = 0; f < r.F.rows() && !edge; ++f)
      for (int i = 0; i < 3; ++i)
        edge |= (r.F(f, i) == a && r.F(f, (i + 1) % 3) == b) || (r.F(f, i) == b && r.F(f, (i + 1) % 3) == a);
    if (!edge) break;
  }
  o.locked_seams << a, b;
  EXPECT_TRUE(testing::has_code(propose_layout(r.V, r.F, o).report, ErrorCode::SeamNotMeshEdge));
  ProposalOptions d;
  d.detail = std::nan("");
  EXPECT_TRUE(testing::has_code(propose_layout(r.V, r.F, d).report, ErrorCode::InvalidArgument));
  d.detail = 0.5;
  d.attempts.max_attempts = 0;
  EXPECT_TRUE(testing::has_code(propose_layout(r.V, r.F, d).report, ErrorCode::InvalidArgument));
}

// Arcs follow straight edge paths: on the exact polycube every arc of the proposal is the
// shortest edge path between its nodes within its two patches (no staircase).
TEST(Proposal, ArcsAreShortestEdgePaths) {
  RandomPolycubeOptions ro;
  ro.seed = 5, ro.noise = 0.2;  // zig-zag invites: noise on every face
  const RandomPolycube r = random_polycube(ro);
  const Proposal p = propose_layout(r.V, r.F);
  ASSERT_TRUE(p.valid);
  const LayoutGraphResult g = build_layout_graph(r.V, r.F, p.seams);
  ASSERT_TRUE(g.report.ok());
  for (const Arc& arc : g.graph.arcs) {
    double len = 0, chord = (r.V.row(arc.vertices.back()) - r.V.row(arc.vertices.front())).norm();
    for (size_t k = 0; k + 1 < arc.vertices.size(); ++k)
      len += (r.V.row(arc.vertices[k + 1]) - r.V.row(arc.vertices[k])).norm();
    EXPECT_LT(len, 1.05 * chord) << "arc from " << arc.vertices.front();
  }
}

// ---------------------------------------------------------------------------------------------
// One test mesh per repair rule: the exact labeling of a polycube, broken locally
// ---------------------------------------------------------------------------------------------

struct Broken {
  RandomPolycube mesh;
  proposal::Context ctx;
  std::vector<int> labels;
  std::vector<int> truth;
};

// The unposed polycube and its exact labeling (argmin of the data term).
std::unique_ptr<Broken> labeled(RandomPolycube mesh) {
  auto b = std::make_unique<Broken>();
  b->mesh = std::move(mesh);
  b->ctx = proposal::make_context(b->mesh.V, b->mesh.F, Eigen::Matrix3d::Identity(),
                                  RowMatrixX2i(0, 2), 0.2);
  b->labels.resize(b->mesh.F.rows());
  for (int f = 0; f < b->mesh.F.rows(); ++f) b->ctx.data.row(f).minCoeff(&b->labels[f]);
  b->truth = b->labels;
  return b;
}

RandomPolycube unposed(std::uint64_t seed, int genus) {
  RandomPolycubeOptions o;
  o.seed = seed, o.genus = genus, o.random_pose = false;
  return random_polycube(o);
}

// Faces within `rings` vertex rings of vertex v.
std::vector<int> disk(const proposal::Context& ctx, int v, int rings) {
  std::set<int> verts = {v}, faces;
  for (int r = 0; r < rings; ++r) {
    std::set<int> next = verts;
    for (int f = 0; f < ctx.num_faces(); ++f)
      for (int k = 0; k < 3; ++k)
        if (verts.count((*ctx.F)(f, k))) {
          faces.insert(f);
          for (int j = 0; j < 3; ++j) next.insert((*ctx.F)(f, j));
        }
    verts.swap(next);
  }
  return {faces.begin(), faces.end()};
}

// A vertex of the +Z face (label 4) far from its boundary.
int deep_vertex(const Broken& b, int label) {
  testing::Mesh m = testing::from(b.mesh);
  const auto deg = testing::seam_degree(m);
  const auto nb = testing::vertex_neighbours(m);
  for (int v = 0; v < m.V.rows(); ++v) {
    const std::vector<int> around = disk(b.ctx, v, 4);
    if (std::all_of(around.begin(), around.end(), [&](int f) { return b.labels[f] == label; }))
      return v;
  }
  return -1;
}

proposal::RepairResult repair(Broken& b, double min_area = 0.0) {
  proposal::RepairParams p;
  p.min_chart_area = min_area;
  return proposal::repair_labels(b.ctx, b.labels, p);
}

// repair(), expecting `rule` to have fired and the labels to be valid after it.
proposal::RepairResult expect_repaired_by(Broken& b, const char* rule, double min_area = 0.0) {
  const auto r = repair(b, min_area);
  EXPECT_GT(r.fired.count(rule), 0u) << rule;
  EXPECT_TRUE(r.valid) << rule << ": " << testing::first_message(r.report);
  return r;
}

// The labeled box and a vertex deep inside its +Z face (label 4), where the rules' breaks go.
std::pair<std::unique_ptr<Broken>, int> box_and_deep_vertex() {
  auto b = labeled(testing::box(3000));
  const int v = deep_vertex(*b, 4);
  EXPECT_GE(v, 0);
  return {std::move(b), v};
}

TEST(ProposalRepair, SmallChartJoinsItsNeighbour) {
  auto [b, v] = box_and_deep_vertex();
  ASSERT_GE(v, 0);
  for (int f : disk(b->ctx, v, 1)) b->labels[f] = 0;  // a speck of +X on the +Z face
  expect_repaired_by(*b, "small_chart", 1e-2);
  EXPECT_EQ(b->labels, b->truth);
}

TEST(ProposalRepair, CornerFreeLoopIslandJoins) {
  auto [b, v] = box_and_deep_vertex();
  for (int f : disk(b->ctx, v, 2)) b->labels[f] = 0;  // an island with a corner-free boundary
  expect_repaired_by(*b, "corner_free_loop");
  EXPECT_EQ(b->labels, b->truth);
}

TEST(ProposalRepair, OppositeChartsGetABand) {
  auto [b, v] = box_and_deep_vertex();
  const std::vector<int> inner = disk(b->ctx, v, 1);
  for (int f : disk(b->ctx, v, 3)) b->labels[f] = 0;  // +X ring ...
  for (int f : inner) b->labels[f] = 1;               // ... around a -X speck
  expect_repaired_by(*b, "opposite_charts");
}

TEST(ProposalRepair, FourChartCornerIsSplit) {
  auto [b, v] = box_and_deep_vertex();
  // Quadrants around v alternate +X / +Y: four charts meet at v.
  const Eigen::RowVector3d c = b->mesh.V.row(v);
  for (int f : disk(b->ctx, v, 3)) {
    const Eigen::RowVector3d m = (b->mesh.V.row(b->mesh.F(f, 0)) + b->mesh.V.row(b->mesh.F(f, 1)) +
                                  b->mesh.V.row(b->mesh.F(f, 2))) / 3.0 - c;
    b->labels[f] = (m.x() > 0) == (m.y() > 0) ? 0 : 2;
  }
  ASSERT_GE(proposal::boundary_valence(b->ctx, b->labels, v), 4);
  expect_repaired_by(*b, "corner_split");
}

TEST(ProposalRepair, TwoCornerChartMerges) {
  auto b = labeled(testing::box(3000));
  // A half-disk of +Y on the crease between two faces: its loop has two corners.
  int v = -1;
  for (int u = 0; u < b->mesh.V.rows() && v < 0; ++u) {
    const std::vector<int> around = disk(b->ctx, u, 3);
    std::set<int> ls;
    for (int f : around) ls.insert(b->labels[f]);
    if (ls.size() == 2 && !ls.count(2) && !ls.count(3)) v = u;
  }
  ASSERT_GE(v, 0);
  for (int f : disk(b->ctx, v, 2)) b->labels[f] = 2;
  expect_repaired_by(*b, "degenerate_arc");
  EXPECT_EQ(proposal::find_charts(b->ctx, b->labels).count(), 6);
}

TEST(ProposalRepair, HandleIsCut) {
  // Genus 1, tunnel along axis a: the faces of axis a together with one tunnel wall's label l
  // (which also labels an outer side) form one chart that runs through the tunnel and back
  // around the outside.
  auto b = labeled(unposed(2, 1));
  bool has_handle = false;
  for (int a = 0; a < 3 && !has_handle; ++a)
    for (int l = 0; l < 6 && !has_handle; ++l) {
      if (l / 2 == a) continue;
      b->labels = b->truth;
      for (int& x : b->labels)
        if (x / 2 == a || x == l) x = 2 * a;
      const LayoutGraphResult g =
          build_layout_graph(b->mesh.V, b->mesh.F, proposal::chart_seams(b->ctx, b->labels));
      has_handle = testing::has_code(g.report, ErrorCode::PatchWithHandle);
    }
  ASSERT_TRUE(has_handle);
  const auto truth_area = [&] {  // area fraction labeled as in the generator
    double out = 0;
    for (size_t f = 0; f < b->labels.size(); ++f) out += (b->labels[f] == b->truth[f]) * b->ctx.area[f];
    return out;
  };
  EXPECT_LT(truth_area(), 0.7);
  const auto r = repair(*b);
  EXPECT_GT(r.fired.count("handle_cut"), 0u);
  // The chart's faces of other normal directions (the tunnel wall, the far side) take their own
  // labels back, which cuts the handle; a strip across it left forced-zero arcs that never
  // converged.
  EXPECT_TRUE(r.valid) << testing::first_message(r.report);
  EXPECT_GT(truth_area(), 0.8);
}

// ---------------------------------------------------------------------------------------------
// Real meshes nobody here made: Debian's libcgal-demo
// ---------------------------------------------------------------------------------------------

RowMatrixX3d cgal_V;  // set by load_cgal
RowMatrixX3i cgal_F;
void load_cgal(const std::string& name) {
  const std::string path = testing::cgal_mesh(name);
  ASSERT_TRUE(std::filesystem::exists(path)) << path << ": libcgal-demo is not installed (.ci/setup installs it)";
  const ObjMesh m = read_off(path);
  cgal_V = m.V, cgal_F = m.F;
}

// The solution of the layout proposed for CGAL's `name` (the proposal expected valid).
void solve_proposed(const std::string& name, Solution& s) {
  load_cgal(name);
  const Proposal p = propose_layout(cgal_V, cgal_F);
  ASSERT_TRUE(p.valid) << name;
  s = solve(cgal_V, cgal_F, p.seams);
}

// Closed manifold models of genus 0..9, 600 to 90K triangles.
const char* const kCgalMeshes[] = {
    "fandisk", "eight",       "knot1", "couplingdown", "handle",   "rotor",  "spool",
    "pinion",  "cow",         "homer", "bunny00",      "triceratops", "elephant", "femur",
    "anchor_dense", "elk", "rotor_small", "bull", "camel", "man", "helmet"};

// More detail never gives fewer charts (an organic shape, where the smoothness term matters).
// Embedding repairs are off: they merge whatever charts the cow's geometry needs, at any detail.
TEST(ProposalCgal, DetailControlsChartCount) {
  load_cgal("cow");
  std::vector<int> charts;
  for (double detail : {0.0, 0.5, 0.9}) {
    ProposalOptions o;
    o.detail = detail;
    o.repair.max_embed_rounds = 0;
    charts.push_back(propose_layout(cgal_V, cgal_F, o).charts);
  }
  EXPECT_LE(charts[0], charts[1]);
  EXPECT_LE(charts[1], charts[2]);
  EXPECT_LT(charts[0], charts[2]);
}

// The embedding rules on real meshes (one attempt each): homer's valid layout (in its frame
// turned by 20 degrees about y) has a polycube defect and triceratops' contradicting arc signs;
// the rules repair them (and charts the repairs took away come back) until the layout embeds.
// Without them neither embeds.
TEST(ProposalCgal, EmbeddingRulesRepairRealLayouts) {
  struct Case {
    const char* name;
    const char* rule;
    double turn_degrees;  // about y, from the proposal's own frame
  };
  for (const Case& c : {Case{"homer", "polycube_defect", 20.0},
                        Case{"triceratops", "infeasible_signs", 0.0}}) {
    const char* name = c.name;
    load_cgal(name);
    ProposalOptions o;
    o.attempts.max_attempts = 1;
    if (c.turn_degrees != 0.0)
      o.rotation = Eigen::AngleAxisd(c.turn_degrees * std::acos(-1.0) / 180.0,
                                     Eigen::Vector3d::UnitY()) *
                   propose_layout(cgal_V, cgal_F, o).rotation;
    const Proposal p = propose_layout(cgal_V, cgal_F, o);
    EXPECT_GT(p.repairs.count(c.rule), 0u) << name;
    EXPECT_GT(p.repairs.count("restore_chart"), 0u) << name;
    EXPECT_TRUE(p.valid && p.embeds && p.maps) << name;
    o.repair.max_embed_rounds = 0;
    const Proposal plain = propose_layout(cgal_V, cgal_F, o);
    ASSERT_TRUE(plain.valid) << name;
    const Solution s = solve(cgal_V, cgal_F, plain.seams);
    EXPECT_FALSE(s.ok() && s.validity.valid) << name;
  }
}

// Area fraction of the triangles whose label points away from their normal (in the proposal's
// frame): those map onto a face of the opposite orientation, folded or squeezed.
double facing_away(const RowMatrixX3d& V, const RowMatrixX3i& F, const Proposal& p) {
  const RowMatrixX3d A = triangle_area_vectors(V, F);
  double away = 0, total = 0;
  for (int f = 0; f < F.rows(); ++f) {
    const Eigen::Vector3d n = p.rotation * A.row(f).transpose();
    total += n.norm();
    if (n.dot(label_direction(p.labels[f])) < 0) away += n.norm();
  }
  return away / total;
}

// The embedding rounds grow only small charts: growing the cow's large side chart round after
// round once labeled 27 % of its area facing away.
TEST(ProposalCgal, LabelsFaceTheirTriangles) {
  for (const char* name : {"cow", "triceratops", "fandisk"}) {
    load_cgal(name);
    const Proposal p = propose_layout(cgal_V, cgal_F);
    ASSERT_TRUE(p.valid) << name;
    EXPECT_LT(facing_away(cgal_V, cgal_F, p), 0.05) << name;
  }
}

// knot1's first layout does not embed; a retry goes through. The retry is one of the listed
// settings, and it maps bijectively.
TEST(ProposalCgal, RetriesUntilTheLayoutGoesThrough) {
  load_cgal("knot1");
  ProposalOptions once;
  once.attempts.max_attempts = 1;
  const Proposal first = propose_layout(cgal_V, cgal_F, once);
  EXPECT_EQ(first.attempts, 1);
  EXPECT_TRUE(first.valid);
  EXPECT_FALSE(first.maps);
  ProposalOptions counted;
  std::vector<std::pair<int, int>> calls;
  counted.attempts.progress = [&](int done, int total) { calls.emplace_back(done, total); };
  const Proposal p = propose_layout(cgal_V, cgal_F, counted);
  ASSERT_TRUE(p.maps) << testing::first_message(p.embedding_report) << testing::first_message(p.map_report);
  EXPECT_GT(p.attempts, 1);
  ASSERT_EQ(int(calls.size()), p.attempts);  // progress after each attempt, of the 9 at most
  for (size_t k = 0; k < calls.size(); ++k) EXPECT_EQ(calls[k], std::pair(int(k) + 1, 9));
  EXPECT_TRUE(p.embeds && p.valid);
  const Solution s = solve(cgal_V, cgal_F, p.seams);
  ASSERT_TRUE(s.ok() && s.validity.valid);
  EXPECT_TRUE(parameterize(s).report.ok());
  const bool listed_detail = std::abs(p.detail - 0.2) < 1e-12 || std::abs(p.detail - 0.7) < 1e-12;
  EXPECT_TRUE(listed_detail || (p.detail == 0.5 && !p.rotation.isApprox(first.rotation)));
  // The log has every setting tried, in order: the first as the single attempt gave it, the one
  // kept among those that went through.
  ASSERT_EQ(int(p.attempt_log.size()), p.attempts);
  const ProposalAttempt& a0 = p.attempt_log[0];
  EXPECT_EQ(a0.detail, 0.5);
  EXPECT_TRUE(a0.rotation.isApprox(first.rotation));
  EXPECT_EQ(a0.charts, first.charts);
  EXPECT_TRUE(a0.valid && a0.map_checked && !a0.maps);
  int kept = 0;
  for (const ProposalAttempt& a : p.attempt_log) {
    EXPECT_GT(a.ms, 0.0);
    EXPECT_EQ(std::isfinite(a.stretch), a.embeds);
    kept += a.maps && a.detail == p.detail && a.rotation.isApprox(p.rotation) && a.charts == p.charts;
  }
  EXPECT_EQ(kept, 1);
}

// Layouts built ahead of their map checks end in the proposal and log of one at a time:
// knot1 goes through on its third attempt, built beside its second; bull's stretched first
// layout gives way to its last.
TEST(ProposalCgal, ParallelAttemptsGiveTheSequentialProposal) {
  for (const char* name : {"knot1", "bull"}) {
    load_cgal(name);
    ProposalOptions one_at_a_time;
    one_at_a_time.attempts.parallel = 1;
    const Proposal a = propose_layout(cgal_V, cgal_F, one_at_a_time);
    const Proposal b = propose_layout(cgal_V, cgal_F);
    ASSERT_TRUE(a.maps) << name;
    EXPECT_GT(a.attempts, 2) << name;
    EXPECT_EQ(a.attempts, b.attempts) << name;
    EXPECT_EQ(a.seams, b.seams) << name;
    EXPECT_EQ(a.labels, b.labels) << name;
    EXPECT_EQ(a.detail, b.detail) << name;
    EXPECT_TRUE(a.rotation.isApprox(b.rotation)) << name;
    ASSERT_EQ(a.attempt_log.size(), b.attempt_log.size()) << name;
    for (size_t k = 0; k < a.attempt_log.size(); ++k) {
      const ProposalAttempt &x = a.attempt_log[k], &y = b.attempt_log[k];
      EXPECT_EQ(x.charts, y.charts) << name << " attempt " << k;
      EXPECT_EQ(x.map_checked, y.map_checked) << name << " attempt " << k;
      EXPECT_EQ(x.maps, y.maps) << name << " attempt " << k;
      EXPECT_EQ(x.stretch, y.stretch) << name << " attempt " << k;
    }
  }
}

// Genus of a connected set of faces with boundary: 2 - 2g = V - E + F + boundary loops.
int face_set_genus(const RowMatrixX3i& F, const std::vector<int>& faces) {
  std::map<std::pair<int, int>, int> edges;  // undirected edge -> faces of the set on it
  std::set<int> verts;
  for (int f : faces)
    for (int k = 0; k < 3; ++k) {
      const int a = F(f, k), b = F(f, (k + 1) % 3);
      ++edges[{std::min(a, b), std::max(a, b)}];
      verts.insert(a);
    }
  std::map<int, int> root;  // union-find over the vertices of boundary edges
  const auto find = [&](int v) {
    while (root[v] != v) v = root[v] = root[root[v]];
    return v;
  };
  for (const auto& [e, n] : edges)
    if (n == 1) root.emplace(e.first, e.first), root.emplace(e.second, e.second);
  for (const auto& [e, n] : edges)
    if (n == 1) root[find(e.first)] = find(e.second);
  std::set<int> loops;
  for (const auto& [v, r] : root) loops.insert(find(v));
  const int chi = int(verts.size()) - int(edges.size()) + int(faces.size());
  return (2 - chi - int(loops.size())) / 2;
}

// Elephant's valid layouts round its curled tail and trunk find no polycube in the first
// ladder's 9 settings: the proposal names those two handles (within 5 % of the area) and the area
// that fills them. The second ladder (more detail, frames turned by 12 degrees) goes through.
TEST(ProposalCgal, SecondLadderTakesElephantThrough) {
  load_cgal("elephant");
  ProposalOptions first_ladder;
  first_ladder.attempts.max_attempts = 9;
  const Proposal a = propose_layout(cgal_V, cgal_F, first_ladder);
  EXPECT_TRUE(a.valid);
  EXPECT_FALSE(a.maps);
  EXPECT_EQ(a.attempts, 9);
  ASSERT_EQ(a.small_handles.size(), 2u);
  EXPECT_EQ(a.fill_area, first_ladder.handle_hint_area);
  ASSERT_FALSE(a.embedding_report.ok());
  EXPECT_EQ(a.embedding_report.errors[0].code, ErrorCode::PatchWithHandle);
  EXPECT_EQ(a.embedding_report.errors[0].faces, a.small_handles[0]);

  const Proposal b = propose_layout(cgal_V, cgal_F);
  ASSERT_TRUE(b.maps);
  EXPECT_GT(b.attempts, 9);
  for (int k = 0; k < 9; ++k) EXPECT_FALSE(b.attempt_log[k].maps) << k;
  EXPECT_TRUE(std::abs(b.detail - 0.7) < 1e-12 || std::abs(b.detail - 0.9) < 1e-12) << b.detail;
  EXPECT_TRUE(b.small_handles.empty());
  EXPECT_EQ(b.fill_area, 0.0);
}

// Femur's two handles are tunnels within a few dozen triangles, below 1e-3 of the area: no
// labeling gives them the eight charts a polycube tunnel needs, and the invalid proposal says so
// first, naming their faces (disjoint sets of genus 1). eight's handles are large: at the same
// area bound none is named, without a bound both are.
TEST(ProposalCgal, NamesHandlesTooSmallForATunnel) {
  load_cgal("femur");
  ProposalOptions once;
  once.attempts.max_attempts = 1;
  const Proposal p = propose_layout(cgal_V, cgal_F, once);
  ASSERT_FALSE(p.valid);
  ASSERT_FALSE(p.report.ok());
  EXPECT_EQ(p.report.errors[0].code, ErrorCode::PatchWithHandle);
  const Eigen::VectorXd area = triangle_area_vectors(cgal_V, cgal_F).rowwise().norm();
  std::set<int> named;
  int handles = 0;
  for (const Error& e : p.report.errors) {
    if (e.code != ErrorCode::PatchWithHandle || !e.patches.empty()) continue;
    ++handles;
    double a = 0;
    for (int f : e.faces) {
      a += area[f];
      EXPECT_TRUE(named.insert(f).second) << "the handles' faces overlap";
    }
    EXPECT_LT(a / area.sum(), 2e-3);
    EXPECT_EQ(face_set_genus(cgal_F, e.faces), 1);
    EXPECT_EQ(e.faces, p.small_handles[handles - 1]);
  }
  EXPECT_EQ(handles, 2);
  ASSERT_EQ(p.small_handles.size(), 2u);
  FillHandlesOptions fill;
  fill.max_area = p.fill_area;  // fills what was named
  EXPECT_EQ(fill_small_handles(cgal_V, cgal_F, fill).filled, 2);

  load_cgal("eight");
  const proposal::Context ctx =
      proposal::make_context(cgal_V, cgal_F, Eigen::Matrix3d::Identity(), RowMatrixX2i(0, 2), 0.2);
  EXPECT_TRUE(proposal::small_handles(ctx, 2e-3).empty());
  const std::vector<std::vector<int>> all = proposal::small_handles(ctx, 1.0);
  ASSERT_EQ(all.size(), 2u);
  for (const std::vector<int>& faces : all) EXPECT_EQ(face_set_genus(cgal_F, faces), 1);
}

// The handles the proposal names are filled when the user asks: femur loses both (genus 2 ->
// 0) with every kept vertex where it was and two caps per handle, and its layout goes through.
TEST(ProposalCgal, FilledHandlesLetFemurGoThrough) {
  load_cgal("femur");
  const FilledMesh m = fill_small_handles(cgal_V, cgal_F);
  ASSERT_TRUE(m.report.ok());
  EXPECT_EQ(m.filled, 2);
  const LayoutGraphResult check = build_layout_graph(m.V, m.F, RowMatrixX2i(0, 2));
  for (const Error& e : check.report.errors)
    EXPECT_EQ(e.code, ErrorCode::TooFewPatches) << error_code_name(e.code);  // closed manifold
  EXPECT_EQ(check.graph.genus, 0);
  int caps = 0;
  for (int v = 0; v < m.V.rows(); ++v)
    if (m.old_vertex[v] < 0) ++caps;
    else EXPECT_EQ(m.V.row(v), cgal_V.row(m.old_vertex[v]));
  EXPECT_EQ(caps, 2 * m.filled);
  EXPECT_GT(triangle_area_vectors(m.V, m.F).rowwise().norm().minCoeff(), 0.0);
  EXPECT_TRUE(propose_layout(m.V, m.F).maps);
}

// Helmet's three handles are large for small handles (its chin guard's, 2-3 % of the area):
// none fits the tunnel bound, so the search widens to the smallest one there is. Filled one
// after the other as named (each fill exactly what was named, the genus one lower), the second
// fill lets the layout through: it embeds and maps.
TEST(ProposalCgal, NamesTheSmallestHandlesUntilTheLayoutGoesThrough) {
  load_cgal("helmet");
  RowMatrixX3d V = cgal_V;
  RowMatrixX3i F = cgal_F;
  int genus = build_layout_graph(V, F, RowMatrixX2i(0, 2)).graph.genus;
  ASSERT_EQ(genus, 3);
  const ProposalOptions defaults;
  Proposal p = propose_layout(V, F);
  ASSERT_FALSE(p.valid);
  EXPECT_GT(p.fill_area, FillHandlesOptions{}.max_area);  // widened past the tunnel bound
  int fills = 0;
  for (; !p.maps && fills < 3; ++fills) {
    ASSERT_FALSE(p.small_handles.empty()) << "fill " << fills;
    EXPECT_LE(p.fill_area, defaults.max_handle_hint_area);
    const Report& led = !p.valid ? p.report : !p.embeds ? p.embedding_report : p.map_report;
    ASSERT_FALSE(led.ok());
    EXPECT_EQ(led.errors[0].code, ErrorCode::PatchWithHandle);
    EXPECT_EQ(led.errors[0].faces, p.small_handles[0]);
    FillHandlesOptions fill;
    fill.max_area = p.fill_area;
    const FilledMesh m = fill_small_handles(V, F, fill);
    ASSERT_EQ(m.filled, int(p.small_handles.size())) << "fill " << fills;
    V = m.V, F = m.F;
    const int filled_genus = build_layout_graph(V, F, RowMatrixX2i(0, 2)).graph.genus;
    EXPECT_EQ(filled_genus, genus - m.filled);
    genus = filled_genus;
    p = propose_layout(V, F);
  }
  EXPECT_TRUE(p.valid && p.embeds && p.maps) << testing::first_message(p.report);
  EXPECT_EQ(fills, 2);
  EXPECT_TRUE(p.small_handles.empty());
}

// Handles of a tunnel's size stay, and the mesh comes back as it was; a mesh that is not closed
// comes back with its error.
TEST(FillHandles, LeavesTunnelsAndBadMeshesAlone) {
  for (std::uint64_t seed : {1, 2, 3, 5, 6, 7}) {
    const RandomPolycube r = generated(seed, true);
    const FilledMesh m = fill_small_handles(r.V, r.F);
    EXPECT_TRUE(m.report.ok());
    EXPECT_EQ(m.filled, 0) << "seed " << seed << " genus " << r.genus;
    EXPECT_EQ(m.V, r.V);
    EXPECT_EQ(m.F, r.F);
  }
  RandomPolycube open = testing::box(500);
  open.F.conservativeResize(open.F.rows() - 1, 3);
  const FilledMesh m = fill_small_handles(open.V, open.F);
  EXPECT_TRUE(testing::has_code(m.report, ErrorCode::OpenMesh));
  EXPECT_EQ(m.filled, 0);
  EXPECT_EQ(m.F, open.F);
}

// Handles in balls of up to 30 % of the area: the same ones are filled at 3,000 triangles (every
// candidate centre and loop root tried) and at 20,000 (centres spaced out, loop roots covering
// the ball), and the fine mesh comes out closed, of the genus left, its kept vertices in place.
TEST(FillHandles, FineMeshesLoseTheHandlesOfCoarseOnes) {
  FillHandlesOptions o;
  o.max_area = 0.3;
  for (std::uint64_t seed : {2, 3, 5}) {
    const RandomPolycube coarse = testing::deformed(seed, 3), fine = testing::deformed(seed, 3, 20000);
    const FilledMesh a = fill_small_handles(coarse.V, coarse.F, o), b = fill_small_handles(fine.V, fine.F, o);
    ASSERT_TRUE(b.report.ok());
    EXPECT_GE(a.filled, 1) << "seed " << seed;
    EXPECT_EQ(b.filled, a.filled) << "seed " << seed;
    const LayoutGraphResult check = build_layout_graph(b.V, b.F, RowMatrixX2i(0, 2));
    for (const Error& e : check.report.errors)  // a closed manifold, one patch
      EXPECT_TRUE(e.code == ErrorCode::TooFewPatches || e.code == ErrorCode::PatchWithHandle)
          << error_code_name(e.code);
    EXPECT_EQ(check.graph.genus, fine.genus - b.filled);
    for (int v = 0; v < b.V.rows(); ++v)
      if (b.old_vertex[v] >= 0) EXPECT_EQ(b.V.row(v), fine.V.row(b.old_vertex[v]));
    EXPECT_GT(triangle_area_vectors(b.V, b.F).rowwise().norm().minCoeff(), 0.0);
  }
}

// On triceratops' layout some arcs' ends are nearly level, and the directions read off the mesh
// contradict: those arcs turn around (within sign_tolerance) and the layout embeds; with no
// tolerance the signs are infeasible.
TEST(ProposalCgal, NearlyLevelArcsTurnAround) {
  load_cgal("triceratops");
  ProposalOptions once;
  once.attempts.max_attempts = 1;
  const Proposal p = propose_layout(cgal_V, cgal_F, once);
  ASSERT_TRUE(p.valid);
  const Solution s = solve(cgal_V, cgal_F, p.seams);
  ASSERT_TRUE(s.ok()) << testing::first_message(s.report);
  EXPECT_TRUE(s.validity.valid);
  ASSERT_FALSE(s.embedding.arcs_turned.empty());
  const EmbeddingOptions defaults;
  const RowMatrixX3d local = s.embedding.frame.to_local(cgal_V);
  for (int a : s.embedding.arcs_turned) {
    const Arc& arc = s.graph.arcs[a];
    const int axis = s.embedding.space.arc_axis[a];
    EXPECT_LT(std::abs(local(s.graph.nodes[arc.v], axis) - local(s.graph.nodes[arc.u], axis)),
              defaults.sign_tolerance);
    // It runs against its mesh direction now.
    const double rise = local(s.graph.nodes[arc.v], axis) - local(s.graph.nodes[arc.u], axis);
    EXPECT_LT(rise * s.embedding.space.arc_lengths(s.graph, s.embedding.offsets)[a], 0.0);
  }
  SolveOptions strict;
  strict.embedding.sign_tolerance = 0;
  EXPECT_TRUE(testing::has_code(solve(cgal_V, cgal_F, p.seams, strict).report,
                                ErrorCode::InfeasibleConstraints));
}

// With a given frame the retries change only the detail.
TEST(ProposalCgal, RetriesKeepTheGivenFrame) {
  load_cgal("cow");
  ProposalOptions o;
  o.rotation = Eigen::Matrix3d::Identity();
  o.attempts.detail_steps = {};  // nothing but turned frames would be left: none are tried
  const Proposal p = propose_layout(cgal_V, cgal_F, o);
  EXPECT_EQ(p.attempts, 1);
  EXPECT_TRUE(p.rotation.isIdentity());
}

// couplingdown (genus 9) in its frame turned by 12 degrees about x: the embedding puts a hole
// of a face outside its outer loop unless the degeneracy rounds keep holes inside (and apart).
TEST(ProposalCgal, HolesStayInsideTheirFaces) {
  load_cgal("couplingdown");
  ProposalOptions o;
  o.attempts.max_attempts = 1;
  const Eigen::Matrix3d R = propose_layout(cgal_V, cgal_F, o).rotation;
  o.rotation = Eigen::AngleAxisd(-12.0 * std::acos(-1.0) / 180.0, Eigen::Vector3d::UnitX()) * R;
  const Proposal p = propose_layout(cgal_V, cgal_F, o);
  ASSERT_TRUE(p.valid);
  const Solution s = solve(cgal_V, cgal_F, p.seams);
  ASSERT_TRUE(s.ok());
  EXPECT_TRUE(s.validity.valid) << testing::first_message(s.validity.report);
  int faces_with_holes = 0;
  for (const Patch& patch : s.graph.patches) faces_with_holes += patch.loops.size() > 1;
  EXPECT_GT(faces_with_holes, 5);
}

// Where a patch's angle on the input exceeds 180 degrees at a corner, the quads there fold while
// the corner's neighbours on the arcs must stay on them; let onto either patch, fewer fold, with
// the same quads about as close to the input. homer keeps 2 of its 4 folded quads by Verdict's
// measure (min SJ -0.70 -> -0.38), since the untangler also judges corners by the input's
// normals: see docs/benchmarks.md.
TEST(ProposalCgal, CornerNeighboursLeaveTheArcsToUnfoldQuads) {
  Solution s;
  ASSERT_NO_FATAL_FAILURE(solve_proposed("homer", s));
  ASSERT_TRUE(s.ok() && s.validity.valid);
  QuadMeshOptions o;
  o.untangle.leave_arcs = false;
  const QuadMeshResult held = quad_mesh(s, o);
  ASSERT_TRUE(held.report.ok());
  ASSERT_GT(held.quality.inverted, 0) << "homer's corners no longer fold: pick another mesh";
  o.untangle.leave_arcs = true;
  const QuadMeshResult freed = quad_mesh(s, o);
  ASSERT_TRUE(freed.report.ok());
  EXPECT_LT(freed.quality.inverted, held.quality.inverted);
  EXPECT_GT(freed.quality.min_scaled_jacobian, held.quality.min_scaled_jacobian);
  EXPECT_LE(freed.quality.turned_over, held.quality.turned_over);
  std::printf("homer: inverted %d -> %d, min SJ %.3f -> %.3f\n", held.quality.inverted,
              freed.quality.inverted, held.quality.min_scaled_jacobian,
              freed.quality.min_scaled_jacobian);
  EXPECT_LE(freed.quality.hausdorff, 1.05 * held.quality.hausdorff);
  EXPECT_EQ(freed.mesh.Q, held.mesh.Q);
  for (int n = 0; n < freed.mesh.node_vertex.size(); ++n)
    EXPECT_EQ(freed.mesh.V.row(freed.mesh.node_vertex[n]), held.mesh.V.row(held.mesh.node_vertex[n]));
}

// rotor: a max-min pass leaves quads it pushed under the bound next to its region; another pass
// from them raises the minimum scaled Jacobian further (0.005 after one pass, 0.187 after three),
// never lowering it.
TEST(ProposalCgal, RepeatedUntanglePassesRaiseTheMinimum) {
  Solution s;
  ASSERT_NO_FATAL_FAILURE(solve_proposed("rotor", s));
  ASSERT_TRUE(s.ok() && s.validity.valid);
  QuadMeshOptions o;
  o.untangle.passes = 1;
  const QuadMeshResult once = quad_mesh(s, o);
  o.untangle.passes = QuadUntangleOptions().passes;
  const QuadMeshResult repeated = quad_mesh(s, o);
  ASSERT_TRUE(once.report.ok() && repeated.report.ok());
  EXPECT_GT(repeated.quality.min_scaled_jacobian, once.quality.min_scaled_jacobian + 0.1);
  EXPECT_EQ(repeated.quality.inverted, 0);
  EXPECT_LE(repeated.quality.turned_over, once.quality.turned_over);
  EXPECT_EQ(repeated.mesh.Q, once.mesh.Q);
}

// elk: a bump on a thin plate pokes out of the plate's side (by the patch planes), so the side
// face touches the bump's two top faces. One separation (the bump inside the plate) fixes
// both; taking a second one for the other top face pushed the plate's top down below the bump
// and every layout the proposal tried ended with defects. Now its layout embeds, near the mesh
// (the pending fixes or, on the layouts the floors lead to, the length floors).
TEST(ProposalCgal, ElkEmbedsNearItsMesh) {
  Solution s;
  ASSERT_NO_FATAL_FAILURE(solve_proposed("elk", s));
  ASSERT_TRUE(s.ok()) << testing::first_message(s.report);
  EXPECT_TRUE(s.validity.valid) << testing::first_message(s.validity.report);
  // Near the mesh: no plane far from its patch's own least-squares plane.
  EXPECT_LT((s.embedding.offsets - s.embedding.targets).cwiseAbs().maxCoeff(), 0.05);
}

// elk: the plate's face has a notch one mesh triangle wide, 0.013 by 0.016 on the polycube,
// whose two walls and bottom are neighbours of the same few vertices (a free vertex there had
// to lie left of both walls at once). Splitting those vertices' edges leaves the untangler a
// foldover-free map, which goes on through the quad mesh.
TEST(ProposalCgal, ElkNotchMapsWithoutFolds) {
  Solution s;
  ASSERT_NO_FATAL_FAILURE(solve_proposed("elk", s));
  ASSERT_TRUE(s.ok() && s.validity.valid) << testing::first_message(s.validity.report);
  const ParameterizationResult r = parameterize(s);
  EXPECT_TRUE(r.report.ok()) << testing::first_message(r.report);
  EXPECT_EQ(r.param.inverted, 0);
  EXPECT_EQ(r.param.degenerate, 0);
  const QuadMeshResult q = quad_mesh(s);
  EXPECT_TRUE(q.report.ok()) << testing::first_message(q.report);
}

// knot1: long curved arcs the patch planes squeeze far below their length on the mesh leave
// patches the map must crush; the length floor keeps them and the mean distortion drops.
TEST(ProposalCgal, LengthFloorLowersTheMapsDistortion) {
  load_cgal("knot1");
  const Proposal p = propose_layout(cgal_V, cgal_F);
  ASSERT_TRUE(p.valid);
  SolveOptions squeezed;
  squeezed.embedding.length_floor = 0;
  const Solution with = solve(cgal_V, cgal_F, p.seams);
  const Solution without = solve(cgal_V, cgal_F, p.seams, squeezed);
  ASSERT_TRUE(with.ok() && with.validity.valid && without.ok() && without.validity.valid);
  const ParameterizationResult a = parameterize(with);
  const ParameterizationResult b = parameterize(without);
  ASSERT_TRUE(a.report.ok() && b.report.ok());
  EXPECT_LT(a.param.dirichlet_mean, 0.75 * b.param.dirichlet_mean);
}

// Bull's first layout goes through with its arcs stretched; a later attempt with less stretch
// maps with much lower distortion and no folded quads.
TEST(ProposalCgal, StretchedLayoutGivesWayToALessStretchedOne) {
  load_cgal("bull");
  ProposalOptions first;
  first.attempts.max_stretch = 0;
  const Proposal a = propose_layout(cgal_V, cgal_F, first);
  const Proposal b = propose_layout(cgal_V, cgal_F);
  ASSERT_TRUE(a.maps && b.maps);
  EXPECT_GT(b.attempts, a.attempts);
  const Solution sa = solve(cgal_V, cgal_F, a.seams), sb = solve(cgal_V, cgal_F, b.seams);
  const double da = parameterize(sa).param.dirichlet_mean;
  const double db = parameterize(sb).param.dirichlet_mean;
  EXPECT_LT(db, 0.6 * da);
  const QuadMeshResult qa = quad_mesh(sa), qb = quad_mesh(sb);
  ASSERT_TRUE(qa.report.ok() && qb.report.ok());
  EXPECT_LT(qb.quality.inverted, qa.quality.inverted);
}

// One row of the table: the proposal, and on a valid one the pipeline after it.
struct CgalRow {
  Proposal proposal;
  double ms = 0;
  std::string state = "-";   // what solve() gave
  bool polycube = false;     // solve() gave a valid polycube
  std::optional<ParameterizationResult> param;  // of that polycube
  std::optional<QuadMeshResult> quads;    // of that polycube, default cell size
};

CgalRow run_pipeline(const RowMatrixX3d& V, const RowMatrixX3i& F) {
  CgalRow row;
  const auto t0 = std::chrono::steady_clock::now();
  row.proposal = propose_layout(V, F);
  row.ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  if (!row.proposal.valid) {
    row.state = std::string("proposal: ") + error_code_name(row.proposal.report.errors[0].code);
    return row;
  }
  const Solution s = solve(V, F, row.proposal.seams);
  row.polycube = s.ok() && s.validity.valid;
  row.state = !s.ok() ? std::string("fails: ") + error_code_name(s.report.errors[0].code)
              : row.polycube ? "valid polycube" : "polycube with defects";
  if (!row.polycube) return row;
  row.param = parameterize(s);
  row.quads = quad_mesh(s);
  return row;
}

void print_row(const std::string& name, long tris, int genus, const CgalRow& row) {
  std::printf("%-14s %7ld %5d %6d %7d %7.0f %5s %-22s", name.c_str(), tris, genus,
              row.proposal.charts, row.proposal.corners, row.ms, row.proposal.valid ? "yes" : "no",
              row.state.c_str());
  if (row.param)
    std::printf(" %10.3g %10.3g %8d", row.param->param.dirichlet_mean,
                row.param->param.area_ratio_mean, row.param->param.inverted);
  if (row.quads && row.quads->report.ok())
    std::printf(" %7d %8.3f %6d %6d", row.quads->quality.faces,
                row.quads->quality.min_scaled_jacobian, row.quads->quality.folded,
                row.quads->quality.turned_over);
  else if (row.quads)
    std::printf(" %-16s", error_code_name(row.quads->report.errors[0].code));
  std::printf("\n");
}

TEST(ProposalCgal, RealMeshesGiveValidLayouts) {
  int tried = 0, valid = 0, solved = 0, through = 0;
  std::printf("%-14s %7s %5s %6s %7s %7s %5s %-22s %10s %10s %8s %7s %8s %6s %6s\n", "mesh",
              "tris", "genus", "charts", "corners", "ms", "valid", "solve", "dirichlet",
              "area_ratio", "inverted", "quads", "quad_SJ", "folded", "turned");
  for (const char* name : kCgalMeshes) {
    load_cgal(name);
    const RowMatrixX3d& V = cgal_V;
    const RowMatrixX3i& F = cgal_F;
    const LayoutGraphResult mesh_check = build_layout_graph(V, F, RowMatrixX2i(0, 2));
    if (!mesh_check.report.ok() && !testing::has_code(mesh_check.report, ErrorCode::TooFewPatches) &&
        !testing::has_code(mesh_check.report, ErrorCode::PatchWithHandle))
      continue;  // not a closed manifold: not part of the set
    ++tried;
    const CgalRow row = run_pipeline(V, F);
    valid += row.proposal.valid;
    solved += row.polycube;
    print_row(name, F.rows(), mesh_check.graph.genus, row);
    // With the small handles the proposal names filled, as often as it names some (the
    // clean-up the user may ask for): shown, not counted. Femur's are too small for a tunnel;
    // elephant's valid layout embeds nowhere round its two within about 4 % of the area each;
    // helmet's two chin-guard handles are named one after the other.
    RowMatrixX3d filled_V = V;
    RowMatrixX3i filled_F = F;
    int filled = 0;
    for (Proposal q = row.proposal; !q.small_handles.empty();) {
      FillHandlesOptions fo;
      fo.max_area = q.fill_area;
      const FilledMesh m = fill_small_handles(filled_V, filled_F, fo);
      if (m.filled == 0) break;
      filled_V = m.V, filled_F = m.F, filled += m.filled;
      const CgalRow r = run_pipeline(filled_V, filled_F);
      print_row(std::string(name) + "+fill", filled_F.rows(), mesh_check.graph.genus - filled, r);
      q = r.proposal;
    }
    if (!row.polycube) continue;
    // A folded map is never handed on silently: inverted triangles come with an error.
    const Parameterization& pm = row.param->param;
    EXPECT_EQ(row.param->report.ok(), pm.inverted == 0 && pm.degenerate == 0) << name;
    through += row.param->report.ok() && row.quads->report.ok();
  }
  std::printf("valid proposals %d / %d, valid polycubes %d / %d, through quads %d / %d\n", valid,
              tried, solved, tried, through, tried);
  ASSERT_GE(tried, 10);
  // Floors: 90 % valid proposals and the whole pipeline without an inverted triangle on every
  // valid one (femur and helmet need their handles filled first).
  EXPECT_GE(valid, 0.9 * tried);
  EXPECT_GE(solved, 19);
  EXPECT_GE(through, 19);
}

}  // namespace
}  // namespace polycube
