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

}  // namespace polycube
