// The proposal's view of the mesh (aligned normals, data term, locked edges) and of a labeling
// (charts, boundary valence, seams).
#include "proposal/proposal_internal.h"

#include <algorithm>
#include <cmath>

namespace polycube::proposal {

// ---------------------------------------------------------------------------------------------
// Context
// ---------------------------------------------------------------------------------------------

Report check_closed_mesh(const RowMatrixX3d& V, const RowMatrixX3i& F, const RowMatrixX2i& locked) {
  const LayoutGraphResult r = build_layout_graph(V, F, locked);
  Report out;
  for (const Error& e : r.report.errors)
    if (e.code <= ErrorCode::MultipleComponents || e.code == ErrorCode::SeamNotMeshEdge) out.add(e);
  return out;
}

Context make_context(const RowMatrixX3d& V, const RowMatrixX3i& F, const Eigen::Matrix3d& R,
                     const RowMatrixX2i& locked, double sigma) {
  Context ctx;
  ctx.V = &V;
  ctx.F = &F;
  ctx.topo = detail::build_topology(F, int(V.rows()));
  const RowMatrixX3d A = triangle_area_vectors(V, F);
  const int nf = int(F.rows());
  ctx.normals.resize(nf, 3);
  ctx.area.resize(nf);
  for (int f = 0; f < nf; ++f) {
    const double a = A.row(f).norm();
    ctx.area[f] = 0.5 * a;
    const Eigen::Vector3d n = a > 0 ? Eigen::Vector3d(R * A.row(f).transpose() / a)
                                    : Eigen::Vector3d::Zero();
    ctx.normals.row(f) = n.transpose();
  }
  const double total = ctx.area.sum();
  ctx.edge_scale = std::sqrt(total);
  ctx.area /= total;
  // Gregson 2011: fidelity 1 - exp(-((n.d - 1) / sigma)^2 / 2), weighted by area.
  ctx.data.resize(nf, 6);
  for (int f = 0; f < nf; ++f)
    for (int l = 0; l < 6; ++l) {
      const double x = (ctx.normals.row(f).dot(label_direction(l)) - 1.0) / sigma;
      ctx.data(f, l) = ctx.area[f] * (1.0 - std::exp(-0.5 * x * x));
    }
  ctx.locked.assign(3 * nf, 0);
  for (int s = 0; s < locked.rows(); ++s)
    for (int h : {ctx.topo.find(locked(s, 0), locked(s, 1)), ctx.topo.find(locked(s, 1), locked(s, 0))})
      if (h >= 0) ctx.locked[h] = 1;
  return ctx;
}

// ---------------------------------------------------------------------------------------------
// Charts
// ---------------------------------------------------------------------------------------------

Charts find_charts(const Context& ctx, const std::vector<int>& labels) {
  const int nf = ctx.num_faces();
  Charts c;
  c.face_chart.assign(nf, -1);
  std::vector<int> stack;
  for (int f0 = 0; f0 < nf; ++f0) {
    if (c.face_chart[f0] >= 0) continue;
    const int id = c.count();
    c.label.push_back(labels[f0]);
    c.area.push_back(0.0);
    c.faces.emplace_back();
    c.face_chart[f0] = id;
    stack.assign(1, f0);
    while (!stack.empty()) {
      const int f = stack.back();
      stack.pop_back();
      c.area[id] += ctx.area[f];
      c.faces[id].push_back(f);
      for (int h = 3 * f; h < 3 * f + 3; ++h) {
        const int g = ctx.topo.twin[h] / 3;
        if (c.face_chart[g] < 0 && !separates(ctx, labels, h)) {
          c.face_chart[g] = id;
          stack.push_back(g);
        }
      }
    }
  }
  return c;
}

int boundary_valence(const Context& ctx, const std::vector<int>& labels, int v) {
  int n = 0;
  for (int k = ctx.topo.out_start[v]; k < ctx.topo.out_start[v + 1]; ++k)
    n += separates(ctx, labels, ctx.topo.out_he[k]);
  return n;
}

std::vector<int> vertex_fan(const Context& ctx, int v) {
  std::vector<int> fan;
  const int h0 = ctx.topo.out_he[ctx.topo.out_start[v]];
  int h = h0;
  do {
    fan.push_back(h / 3);
    h = ctx.topo.rotate_ccw(h);
  } while (h != h0 && h >= 0);
  return fan;
}

RowMatrixX2i chart_seams(const Context& ctx, const std::vector<int>& labels) {
  std::vector<std::pair<int, int>> edges;
  for (int h = 0; h < 3 * ctx.num_faces(); ++h) {
    const int a = ctx.topo.from(h), b = ctx.topo.to(h);
    if (a < b && separates(ctx, labels, h)) edges.emplace_back(a, b);
  }
  std::sort(edges.begin(), edges.end());
  RowMatrixX2i S(Eigen::Index(edges.size()), 2);
  for (size_t i = 0; i < edges.size(); ++i) S.row(Eigen::Index(i)) << edges[i].first, edges[i].second;
  return S;
}

double data_cost(const Context& ctx, const std::vector<int>& faces, int l) {
  double c = 0;
  for (int f : faces) c += ctx.data(f, l);
  return c;
}

}  // namespace polycube::proposal
