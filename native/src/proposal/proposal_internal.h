// Internals of the layout proposal shared by its steps (one step per .cpp file):
// orientation.cpp, labeling.cpp, charts.cpp, repair.cpp (with embedding_feedback.cpp, both
// members of the Repairer in repairer.h), arcs.cpp, small_handles.cpp, proposal.cpp.
#pragma once

#include "detail/mesh_topology.h"
#include "polycube/layout_graph.h"
#include "polycube/proposal.h"

#include <atomic>
#include <map>
#include <string>
#include <vector>

namespace polycube::proposal {

// The mesh as every step sees it: topology, aligned normals, the data term, locked edges.
struct Context {
  const RowMatrixX3d* V = nullptr;
  const RowMatrixX3i* F = nullptr;
  detail::MeshTopology topo;
  RowMatrixX3d normals;               // #F unit normals in the aligned frame
  Eigen::VectorXd area;               // #F area / total area
  Eigen::Matrix<double, Eigen::Dynamic, 6, Eigen::RowMajor> data;  // #F by 6 data cost
  std::vector<char> locked;           // #3F: half-edge on a locked seam
  double edge_scale = 1.0;            // sqrt(total area): lengths are measured in it
  int num_faces() const { return int(F->rows()); }
};

// Mesh problems no labeling works around (not closed, not manifold, several components), and
// locked seams (#S by 2) that are no edges of it. A mesh without all its seams is one patch or
// few, so the graph-level errors (too few patches, a patch with handles, loose seam ends) are
// expected here and dropped.
Report check_closed_mesh(const RowMatrixX3d& V, const RowMatrixX3i& F,
                         const RowMatrixX2i& locked = RowMatrixX2i(0, 2));

// R: aligned = R * mesh. `locked` pairs that are no mesh edge are ignored (the validator of
// the result reports them).
Context make_context(const RowMatrixX3d& V, const RowMatrixX3i& F, const Eigen::Matrix3d& R,
                     const RowMatrixX2i& locked, double sigma);

// ---- orientation.cpp --------------------------------------------------------------------
// The rotation maximizing sum_f |A_f| * |R n_f|_4^4 over the triangle area vectors A (#F by 3).
Eigen::Matrix3d most_axis_aligned_rotation(const RowMatrixX3d& area_vectors);

// ---- labeling.cpp -----------------------------------------------------------------------
struct LabelingParams {
  double smoothness = 0.01;   // weight of the boundary length (lengths / sqrt(total area))
  double crease_width = 0.25;
  int max_cycles = 3;
  // Set by a caller that no longer needs the result: the expansions stop, the labels unfinished.
  const std::atomic<bool>* cancel = nullptr;
};
// Alpha-expansion over the six labels, max-flow by Boost's boykov_kolmogorov_max_flow. Starts
// from the per-face best label; edges on locked seams cost nothing to cut.
std::vector<int> graph_cut_labels(const Context& ctx, const LabelingParams& params);

// ---- charts.cpp -------------------------------------------------------------------------
struct Charts {
  std::vector<int> face_chart;  // #F
  std::vector<int> label;       // #C
  std::vector<double> area;     // #C (fractions of the total)
  std::vector<std::vector<int>> faces;  // #C
  int count() const { return int(label.size()); }
};

// Half-edge h separates two charts: different labels, or a locked seam.
inline bool separates(const Context& ctx, const std::vector<int>& labels, int h) {
  const int g = ctx.topo.twin[h];
  return labels[h / 3] != labels[g / 3] || ctx.locked[h];
}
Charts find_charts(const Context& ctx, const std::vector<int>& labels);
// Number of chart boundary edges at vertex v (its seam valence).
int boundary_valence(const Context& ctx, const std::vector<int>& labels, int v);
// Boundary loops of a set of faces: outside(h) tells that half-edge h of the set has no twin in
// it; from each such h not yet marked, the loop walks to the next one round its end vertex
// inside the set. mark(h) marks h and tells whether it was unmarked. A vertex where the set
// pinches is passed once per fan.
template <class Outside, class Mark>
int boundary_loops(const Context& ctx, const std::vector<int>& faces, const Outside& outside,
                   const Mark& mark) {
  int loops = 0;
  for (int f : faces)
    for (int h0 = 3 * f; h0 < 3 * f + 3; ++h0) {
      if (!outside(h0) || !mark(h0)) continue;
      ++loops;
      for (int h = h0;;) {
        h = ctx.topo.next(h);
        while (!outside(h)) h = ctx.topo.next(ctx.topo.twin[h]);
        if (!mark(h)) break;
      }
    }
  return loops;
}
// Faces around v, counter-clockwise from outside.
std::vector<int> vertex_fan(const Context& ctx, int v);
// Chart boundary edges as vertex pairs (low, high), sorted.
RowMatrixX2i chart_seams(const Context& ctx, const std::vector<int>& labels);
// Summed data cost of giving `faces` the label l.
double data_cost(const Context& ctx, const std::vector<int>& faces, int l);

// ---- repair.cpp, embedding_feedback.cpp -------------------------------------------------
struct RepairParams {
  int max_rounds = 200;
  double min_chart_area = 2.5e-4;  // fraction of the total area
  int max_embed_rounds = 0;        // repairs of embedding problems; 0: topology only
  LayoutGraphOptions graph;
  // Set by a caller that no longer needs the result: the rounds stop, the labels unfinished.
  const std::atomic<bool>* cancel = nullptr;
};
struct RepairResult {
  bool valid = false;
  bool embeds = false;      // solve() gives a valid polycube (checked when max_embed_rounds > 0)
  Report report;            // the validator's last errors
  Report embedding_report;  // embedding_problems() of the result when valid but !embeds
  std::map<std::string, int> fired;  // rule name -> count
};
// Validator of a proposal: layout graph, coloring and shape space on the chart seams.
Report validate_seams(const Context& ctx, const RowMatrixX2i& seams,
                      const LayoutGraphOptions& options, LayoutGraph* graph = nullptr);
// What solve() on the chart seams of a valid layout reports against its polycube: infeasible
// sign constraints, or the defects the separation rounds left (empty: a valid polycube).
// `graph` receives solve()'s layout graph, whose patch ids the errors use.
Report embedding_problems(const Context& ctx, const std::vector<int>& labels,
                          LayoutGraph* graph = nullptr);
// Local relabelings until the charts form a valid polycube graph (or max_rounds).
RepairResult repair_labels(const Context& ctx, std::vector<int>& labels,
                           const RepairParams& params);

// ---- small_handles.cpp ------------------------------------------------------------------
// Handles of the mesh that fit in a ball of whole vertex rings below `max_area` (fraction of
// the total): for each, the faces of the smallest such ball, the balls disjoint. A polycube
// tunnel needs a ring of four wall charts and another around its bridge; a handle within a
// few dozen triangles (a defect of the mesh) leaves no room for them.
std::vector<std::vector<int>> small_handles(const Context& ctx, double max_area);

// ---- arcs.cpp ---------------------------------------------------------------------------
// Replaces every arc of the valid layout `graph` (built from `labels`) by the shortest edge
// path between its nodes within a corridor of its two charts (sharp edges cheaper, as the
// options say), relabeling the corridor. Arcs touching locked seams keep their path. Returns
// the number of arcs changed.
int straighten_arcs(const Context& ctx, const LayoutGraph& graph, std::vector<int>& labels,
                    const ProposalOptions::Arcs& options);

}  // namespace polycube::proposal
