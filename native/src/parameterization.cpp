#include "polycube/parameterization.h"

#include "detail/face_polygons.h"
#include "detail/stage_timer.h"
#include "detail/split_chords.h"
#include "detail/untangle.h"
#include "detail/unit_scale.h"
#include "detail/uv_pack.h"
#include "scaled_solution.h"

#include <Eigen/Dense>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <limits>
#include <numeric>
#include <sstream>

namespace polycube {

namespace {

using detail::RowMatrixX2d;

// ============================================================================================
// A face's 2D frame: in-plane coordinates seen from outside, so that the triangles and the
// face's outer loop run counter-clockwise.
// ============================================================================================

struct FaceFrame {
  int axis = 0, u = 1, v = 2;  // mirrored faces (sign < 0) swap u and v
  double offset = 0;

  FaceFrame(const PolycubeFace& f, const RowMatrixX3d& nodes) : axis(f.axis) {
    u = (axis + 1) % 3, v = (axis + 2) % 3;
    if (f.sign < 0) std::swap(u, v);
    offset = nodes(f.loops[0][0], axis);
  }
  Eigen::Vector2d project(const Eigen::RowVector3d& p) const { return {p[u], p[v]}; }
  Eigen::RowVector3d lift(const Eigen::Vector2d& q) const {
    Eigen::RowVector3d p;
    p[axis] = offset, p[u] = q.x(), p[v] = q.y();
    return p;
  }
};

double face_area(const PolycubeFace& f, const FaceFrame& frame, const RowMatrixX3d& nodes) {
  double area = 0;
  for (const auto& loop : f.loops) {
    detail::Ring ring;
    for (int n : loop) ring.push_back(frame.project(nodes.row(n)));
    area += detail::signed_area(ring);
  }
  return area;
}

// ============================================================================================
// Boundary: nodes on the corners, arc vertices on the edges by arc-length ratio.
// ============================================================================================

void place_boundary(const Solution& s, const RowMatrixX3d& V, RowMatrixX3d& out,
                    std::vector<char>& on_seam) {
  for (const Arc& arc : s.graph.arcs) {
    const std::vector<int>& c = arc.vertices;
    std::vector<double> along(c.size(), 0.0);
    for (size_t i = 1; i < c.size(); ++i) along[i] = along[i - 1] + (V.row(c[i]) - V.row(c[i - 1])).norm();
    const Eigen::RowVector3d a = s.polycube.nodes.row(arc.u), b = s.polycube.nodes.row(arc.v);
    for (size_t i = 0; i < c.size(); ++i) {
      out.row(c[i]) = a + (along[i] / along.back()) * (b - a);
      on_seam[c[i]] = 1;
    }
  }
  // Exactly the corner, not a rounded end of an arc.
  for (int n = 0; n < s.graph.num_nodes(); ++n) out.row(s.graph.nodes[n]) = s.polycube.nodes.row(n);
}

// ============================================================================================
// One patch: Tutte map with all loops fixed, untangled when it folds, relaxed once it does not.
// ============================================================================================

struct PatchOutcome {
  int initial_folds = 0;
  int folds = 0;
  bool untangled = false;
  bool stopped = false;  // left unfinished: another patch stayed folded first
};

// stop (with ParameterizationOptions::stop_at_first_fold): set by the first patch left folded.
PatchOutcome map_patch(const detail::SplitMesh& mesh, const std::vector<int>& faces,
                       const std::vector<char>& on_seam, const FaceFrame& frame, double area,
                       const ParameterizationOptions& options, std::atomic<bool>* stop,
                       RowMatrixX3d& out) {
  std::vector<int> verts;
  verts.reserve(3 * faces.size());
  for (int f : faces)
    for (int i = 0; i < 3; ++i) verts.push_back(mesh.F(f, i));
  std::sort(verts.begin(), verts.end());
  verts.erase(std::unique(verts.begin(), verts.end()), verts.end());
  auto local = [&](int g) { return int(std::lower_bound(verts.begin(), verts.end(), g) - verts.begin()); };

  const int n = int(verts.size());
  RowMatrixX3i F(faces.size(), 3);
  for (size_t k = 0; k < faces.size(); ++k)
    for (int i = 0; i < 3; ++i) F(k, i) = local(mesh.F(faces[k], i));
  RowMatrixX3d P(n, 3);
  RowMatrixX2d X = RowMatrixX2d::Zero(n, 2);
  std::vector<char> fixed(n);
  for (int i = 0; i < n; ++i) {
    P.row(i) = mesh.V.row(verts[i]);
    fixed[i] = on_seam[verts[i]];
    if (fixed[i]) X.row(i) = frame.project(out.row(verts[i])).transpose();
  }

  const bool cotangent = options.weights == ParameterizationOptions::Weights::Cotangent;
  detail::tutte_map(F, P, fixed, {cotangent, options.cotangent_floor}, X);
  const double min_area = options.degenerate_area * area;
  PatchOutcome r;
  r.initial_folds = int(detail::folded_triangles(F, X, min_area).size());
  r.folds = r.initial_folds;
  const double mesh_area = 0.5 * triangle_area_vectors(P, F).rowwise().norm().sum();
  const detail::ReferenceTriangles ref = detail::reference_triangles(F, P, area / mesh_area);
  if (r.initial_folds > 0) {
    r.folds = detail::untangle(F, ref, fixed, min_area, options.untangle, X, stop);
    r.untangled = true;
  }
  if (stop && r.folds > 0) r.stopped = stop->exchange(true);
  if (stop && *stop) return r;  // the map is not bijective: relaxing is wasted
  if (options.relax.enabled && r.folds == 0) detail::relax(F, ref, fixed, min_area, options.relax, X);
  for (int i = 0; i < n; ++i)
    if (!fixed[i]) out.row(verts[i]) = frame.lift(X.row(i).transpose());
  return r;
}

// ============================================================================================
// Figures: folds in the output, distortion against the input.
// ============================================================================================

void count_folds(const std::vector<FaceFrame>& frames, const std::vector<double>& areas,
                 double degenerate_area, Parameterization& p) {
  p.inverted = p.degenerate = 0;
  for (int f = 0; f < p.F.rows(); ++f) {
    const FaceFrame& fr = frames[p.face_patch[f]];
    auto corner = [&](int i) { return fr.project(p.V.row(p.F(f, i))); };
    const double a = detail::triangle_area_2d(corner(0), corner(1), corner(2));
    const double eps = degenerate_area * areas[p.face_patch[f]];
    p.degenerate += std::abs(a) <= eps;
    p.inverted += a < -eps;
  }
}

// Singular values of the linear map from triangle f of `from` onto triangle f of `to`. Shapes
// are unsigned: folds are counted by count_folds, not here.
Eigen::Vector2d singular_values(const RowMatrixX3d& from, const RowMatrixX3d& to,
                                const Eigen::Vector3i& t) {
  auto flat = [&](const RowMatrixX3d& P) {
    return detail::laid_flat((P.row(t[1]) - P.row(t[0])).transpose(), (P.row(t[2]) - P.row(t[0])).transpose());
  };
  return Eigen::JacobiSVD<Eigen::Matrix2d>(flat(to) * flat(from).inverse()).singularValues();
}

void distortion(const RowMatrixX3d& mesh, Parameterization& p) {
  const RowMatrixX3d a_mesh = triangle_area_vectors(mesh, p.F);
  const double total_mesh = a_mesh.rowwise().norm().sum();
  const double total_cube = triangle_area_vectors(p.V, p.F).rowwise().norm().sum();
  const RowMatrixX3d scaled = std::sqrt(total_mesh / total_cube) * p.V;
  const double inf = std::numeric_limits<double>::infinity();
  double d_sum = 0, r_sum = 0;
  p.dirichlet_max = p.area_ratio_max = 0;
  for (int f = 0; f < p.F.rows(); ++f) {
    const Eigen::Vector2d s = singular_values(mesh, scaled, p.F.row(f));
    const double det = s[0] * s[1];
    const double dirichlet = det > 0 ? s.squaredNorm() * (1 + 1 / (det * det)) : inf;
    const double ratio = det > 0 ? std::max(det, 1 / det) : inf;
    const double w = a_mesh.row(f).norm();
    d_sum += w * dirichlet, r_sum += w * ratio;
    p.dirichlet_max = std::max(p.dirichlet_max, dirichlet);
    p.area_ratio_max = std::max(p.area_ratio_max, ratio);
  }
  p.dirichlet_mean = d_sum / total_mesh;
  p.area_ratio_mean = r_sum / total_mesh;
}

// ============================================================================================
// UVs: each face's in-plane coordinates, one scale, islands shelf-packed.
// ============================================================================================

void make_uvs(const std::vector<FaceFrame>& frames, double margin, Parameterization& p) {
  const int np = int(frames.size());
  std::vector<Eigen::Vector2d> lo(np, Eigen::Vector2d::Constant(std::numeric_limits<double>::infinity()));
  std::vector<Eigen::Vector2d> hi(np, -lo[0]);
  for (int f = 0; f < p.F.rows(); ++f)
    for (int i = 0; i < 3; ++i) {
      const int q = p.face_patch[f];
      const Eigen::Vector2d x = frames[q].project(p.V.row(p.F(f, i)));
      lo[q] = lo[q].cwiseMin(x), hi[q] = hi[q].cwiseMax(x);
    }
  std::vector<Eigen::Vector2d> sizes(np);
  for (int q = 0; q < np; ++q) sizes[q] = hi[q] - lo[q];
  const detail::Packing pack = detail::pack_rectangles(sizes, margin);
  p.uv.resize(3 * p.F.rows(), 2);
  for (int f = 0; f < p.F.rows(); ++f)
    for (int i = 0; i < 3; ++i) {
      const int q = p.face_patch[f];
      Eigen::Vector2d x = frames[q].project(p.V.row(p.F(f, i))) - lo[q];
      if (pack.turned[q]) x = Eigen::Vector2d(sizes[q].y() - x.y(), x.x());  // +90 degrees
      p.uv.row(3 * f + i) = (pack.origin[q] + pack.scale * x).transpose();
    }
}

Report check_input(const Solution& s) {
  Report r = check_solved(s);
  if (!r.ok()) return r;
  // A Solution's fields are public: its graph may have been swapped for another mesh's.
  const RowMatrixX3d& V = s.input->V;
  const RowMatrixX3i& F = s.input->F;
  const bool sizes = s.graph.face_patch.size() == F.rows() &&
                     V.rows() > *std::max_element(s.graph.nodes.begin(), s.graph.nodes.end());
  if (!sizes || F.size() == 0 || F.minCoeff() < 0 || F.maxCoeff() >= V.rows())
    r.add({ErrorCode::InvalidArgument, "the solution's graph is not of its mesh", {}, {}, {}, {}, {}});
  return r;
}

}  // namespace

ParameterizationResult parameterize(const Solution& solution, const ParameterizationOptions& options) {
  if (const int k = unit_exponent(solution)) {  // at unit scale, V_mesh back in the mesh's units
    ParameterizationResult r = parameterize(scaled(solution, k), options);
    r.param.V_mesh = detail::scaled(r.param.V_mesh, -k);
    return r;
  }
  ParameterizationResult result;
  result.report = check_input(solution);
  if (!result.report.ok()) return result;
  const RowMatrixX3d& V = solution.input->V;
  const RowMatrixX3i F = outward_faces(V, solution.input->F);
  detail::StageTimer timer(result.time_ms);
  const LayoutGraph& graph = solution.graph;
  const Polycube& pc = solution.polycube;
  Parameterization& p = result.param;

  RowMatrixX3d boundary = RowMatrixX3d::Zero(V.rows(), 3);
  std::vector<char> on_seam(V.rows(), 0);
  place_boundary(solution, V, boundary, on_seam);
  timer.lap("boundary");

  const int np = graph.num_patches();
  RowMatrixX3d normals = RowMatrixX3d::Zero(np, 3);
  for (int q = 0; q < np; ++q) normals(q, pc.faces[q].axis) = pc.faces[q].sign;
  detail::SplitMesh mesh = detail::split_chords(V, F, graph.face_patch, on_seam);
  on_seam.resize(mesh.V.rows(), 0);
  detail::split_boxed_in_vertices(mesh, on_seam, boundary, normals);
  p.split_vertices = int(mesh.V.rows() - V.rows());
  p.V = RowMatrixX3d::Zero(mesh.V.rows(), 3);
  p.V.topRows(V.rows()) = boundary;
  timer.lap("split");

  std::vector<FaceFrame> frames;
  std::vector<double> areas;
  for (int q = 0; q < np; ++q) {
    frames.emplace_back(pc.faces[q], pc.nodes);
    areas.push_back(face_area(pc.faces[q], frames.back(), pc.nodes));
  }
  std::vector<std::vector<int>> faces(np);
  for (int f = 0; f < mesh.F.rows(); ++f) faces[mesh.face_patch[f]].push_back(f);
  // Largest first, so the big patches do not start last.
  std::vector<int> order(np);
  std::iota(order.begin(), order.end(), 0);
  std::sort(order.begin(), order.end(), [&](int a, int b) { return faces[a].size() > faces[b].size(); });
  std::vector<PatchOutcome> outcome(np);
  std::atomic<bool> folded{false};
  std::atomic<bool>* stop = options.stop_at_first_fold ? &folded : nullptr;
  tbb::parallel_for(0, np, [&](int k) {
    const int q = order[k];
    if (folded) outcome[q].stopped = true;
    else outcome[q] = map_patch(mesh, faces[q], on_seam, frames[q], areas[q], options, stop, p.V);
  });
  timer.lap("patches");

  p.F = std::move(mesh.F);
  p.face_patch = std::move(mesh.face_patch);
  p.parent_face = std::move(mesh.parent_face);
  p.V_mesh = std::move(mesh.V);
  p.initial_folds.resize(np);
  for (int q = 0; q < np; ++q) {
    p.initial_folds[q] = outcome[q].initial_folds;
    p.untangled_patches += outcome[q].untangled;
    if (outcome[q].folds == 0 || outcome[q].stopped) continue;
    std::ostringstream msg;
    msg << "patch " << q << ": " << outcome[q].folds << " triangle(s) stay folded on its face";
    Error e{ErrorCode::SelfIntersection, msg.str(), {}, {}, {}, {q}, {}};
    for (int f : faces[q]) e.faces.push_back(p.parent_face[f]);
    std::sort(e.faces.begin(), e.faces.end());
    e.faces.erase(std::unique(e.faces.begin(), e.faces.end()), e.faces.end());
    result.report.add(std::move(e));
  }
  if (folded) return result;
  make_uvs(frames, options.uv.margin, p);
  timer.lap("uv");
  count_folds(frames, areas, options.degenerate_area, p);
  distortion(p.V_mesh, p);
  timer.lap("quality");
  return result;
}

}  // namespace polycube
