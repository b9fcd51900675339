#include "polycube/stats.h"

namespace polycube {

Json errors_json(const Report& report) {
  Json list = Json::array();
  for (const Error& e : report.errors)
    list.push_back({{"code", error_code_name(e.code)}, {"message", e.message},
                    {"vertices", e.vertices}, {"edges", e.edges}, {"faces", e.faces},
                    {"patches", e.patches}, {"arcs", e.arcs}});
  return list;
}

Json graph_stats(const LayoutGraph& g) {
  return {{"nodes", g.num_nodes()}, {"arcs", g.num_arcs()}, {"patches", g.num_patches()},
          {"genus", g.genus}, {"inner_loops", g.inner_loops}, {"euler_check", g.euler_check()},
          {"reoriented", g.reoriented}, {"unreferenced_vertices", g.unreferenced.size()}};
}

Json solution_stats(const Solution& s) {
  Json j = graph_stats(s.graph);
  for (const auto& [stage, ms] : s.time_ms) j["time_ms"][stage] = ms;
  if (!s.ok()) return j;
  const Embedding& e = s.embedding;
  j["dimension"] = e.space.dimension();
  j["energy"] = e.energy;
  j["valid"] = s.validity.valid;
  Json R = Json::array();
  for (int r = 0; r < 3; ++r) R.push_back({e.frame.rotation(r, 0), e.frame.rotation(r, 1), e.frame.rotation(r, 2)});
  j["rotation"] = R;
  j["scale"] = e.frame.scale;
  j["translation"] = {e.frame.translation.x(), e.frame.translation.y(), e.frame.translation.z()};
  j["permutation"] = e.permutation;
  j["separations_added"] = int(e.separations_added.size());
  j["arcs_turned"] = e.arcs_turned;
  j["qp_rounds"] = e.rounds;
  j["qp_ms"] = e.qp_ms;
  // Sec. 3.2: corner curvatures of +-pi/2 sum to 2 pi (2 - 2g) and agree with the ones the
  // graph determines.
  int curvature = 0, mismatched = 0;
  for (size_t n = 0; n < s.polycube.curvature.size(); ++n) {
    curvature += s.polycube.curvature[n];
    const int fixed = s.polycube.predetermined[n];
    mismatched += fixed != 0 && fixed != s.polycube.curvature[n];
  }
  j["curvature_sum_half_pi"] = curvature;
  j["gauss_bonnet"] = curvature == 4 * (2 - 2 * s.graph.genus);
  j["predetermined_curvature_mismatches"] = mismatched;
  j["zero_arcs"] = s.validity.zero_arcs;
  j["touching_faces"] = s.validity.touching_faces;
  return j;
}

Json parameterization_stats(const ParameterizationResult& r) {
  const Parameterization& p = r.param;
  Json j = {{"vertices", p.V.rows()}, {"triangles", p.F.rows()}, {"split_vertices", p.split_vertices},
            {"inverted", p.inverted}, {"degenerate", p.degenerate},
            {"initial_folds", p.initial_folds.sum()}, {"untangled_patches", p.untangled_patches},
            {"dirichlet_mean", p.dirichlet_mean}, {"dirichlet_max", p.dirichlet_max},
            {"area_ratio_mean", p.area_ratio_mean}, {"area_ratio_max", p.area_ratio_max}};
  for (const auto& [step, ms] : r.time_ms) j["time_ms"][step] = ms;
  return j;
}

Json quad_mesh_stats(const QuadMeshResult& r) {
  const QuadQuality& q = r.quality;
  Json j = {{"faces", q.faces}, {"vertices", q.vertices}, {"coarse_faces", r.mesh.coarse_faces},
            {"irregular", q.irregular}, {"corners", r.cube.nodes.rows()},
            {"min_scaled_jacobian", q.min_scaled_jacobian}, {"mean_scaled_jacobian", q.mean_scaled_jacobian},
            {"inverted", q.inverted}, {"crushed", q.crushed}, {"turned_over", q.turned_over}, {"folded", q.folded},
            {"min_surface_jacobian", q.min_surface_jacobian}, {"hausdorff", q.hausdorff},
            {"euler", q.euler}, {"size", r.cube.size}, {"moved", r.cube.moved},
            {"onto_solution", r.onto_solution}};
  for (const auto& [step, ms] : r.time_ms) j["time_ms"][step] = ms;
  return j;
}

Json hex_mesh_stats(const HexMeshResult& r) {
  const HexQuality& q = r.quality;
  Json j = {{"hexes", q.hexes}, {"vertices", q.vertices}, {"cells", r.mesh.cells}, {"padding", r.mesh.padding},
            {"min_scaled_jacobian", q.min_scaled_jacobian}, {"mean_scaled_jacobian", q.mean_scaled_jacobian},
            {"inverted", q.inverted}, {"crushed", q.crushed}, {"histogram", q.histogram}, {"boundary_quads", q.boundary_quads},
            {"boundary_euler", q.boundary_euler}, {"boundary_folded", q.boundary_folded}, {"hausdorff", q.hausdorff}, {"size", r.cube.size},
            {"initial_inverted", r.initial_inverted}, {"onto_solution", r.onto_solution}};
  for (const auto& [step, ms] : r.time_ms) j["time_ms"][step] = ms;
  return j;
}

}  // namespace polycube
