// propose_layout: orientation -> graph-cut labeling -> topology repair -> straight arcs.
#include "proposal/proposal_internal.h"

#include "detail/stage_timer.h"

#include <algorithm>

namespace polycube {

namespace {

using proposal::Context;

// The boundary-length weight at detail 0 (lengths in units of sqrt(total area)); a chart of
// relative size r survives the smoothness term roughly when r > 4 * weight / deviation cost.
constexpr double kSmoothnessAtZeroDetail = 0.02;

// Mesh problems the proposal cannot work around. A mesh without seams is one patch, so the
// graph-level errors (too few patches, a patch with handles) are expected here and dropped.
Report check_mesh(const RowMatrixX3d& V, const RowMatrixX3i& F) {
  const LayoutGraphResult r = build_layout_graph(V, F, RowMatrixX2i(0, 2));
  Report out;
  for (const Error& e : r.report.errors)
    if (e.code <= ErrorCode::MultipleComponents) out.add(e);
  return out;
}

// Straightened arcs are kept only if the layout stays valid with the same counts, and still
// embeds if it did.
void straighten(const Context& ctx, const ProposalOptions& options, bool embeds,
                std::vector<int>& labels) {
  LayoutGraph before;
  if (!proposal::validate_seams(ctx, proposal::chart_seams(ctx, labels), {}, &before).ok()) return;
  std::vector<int> trial = labels;
  if (proposal::straighten_arcs(ctx, before, trial, options.arcs.corridor_rings) == 0) return;
  LayoutGraph after;
  if (!proposal::validate_seams(ctx, proposal::chart_seams(ctx, trial), {}, &after).ok()) return;
  if (after.num_nodes() != before.num_nodes() || after.num_patches() != before.num_patches())
    return;
  if (embeds && !proposal::embedding_problems(ctx, trial).ok()) return;
  labels.swap(trial);
}

}  // namespace

Proposal propose_layout(const RowMatrixX3d& V, const RowMatrixX3i& F,
                        const ProposalOptions& options) {
  Proposal out;
  detail::StageTimer timer(out.time_ms);
  out.report = check_mesh(V, F);
  timer.lap("check");
  if (!out.report.ok()) return out;
  const double detail = std::clamp(options.detail, 0.0, 1.0);

  out.rotation = options.rotation ? *options.rotation
                                  : proposal::most_axis_aligned_rotation(triangle_area_vectors(V, F));
  timer.lap("orientation");

  const Context ctx =
      proposal::make_context(V, F, out.rotation, options.locked_seams, options.labeling.sigma);
  proposal::LabelingParams lp;
  lp.smoothness = options.labeling.smoothness * kSmoothnessAtZeroDetail * (1.0 - detail);
  lp.crease_width = options.labeling.crease_width;
  lp.max_cycles = options.labeling.max_cycles;
  std::vector<int> labels = proposal::graph_cut_labels(ctx, lp);
  timer.lap("labeling");

  proposal::RepairParams rp;
  rp.max_rounds = options.repair.max_rounds;
  rp.min_chart_area = options.repair.min_chart_area * 4.0 * (1.0 - detail) * (1.0 - detail);
  rp.max_embed_rounds = options.repair.max_embed_rounds;
  const proposal::RepairResult repaired = proposal::repair_labels(ctx, labels, rp);
  out.repairs = repaired.fired;
  out.embeds = repaired.embeds;
  out.embedding_report = repaired.embedding_report;
  timer.lap("repair");

  if (repaired.valid && options.arcs.straighten) straighten(ctx, options, out.embeds, labels);
  timer.lap("arcs");

  out.seams = proposal::chart_seams(ctx, labels);
  out.report = proposal::validate_seams(ctx, out.seams, {});
  out.valid = out.report.ok();
  out.embeds = out.embeds && out.valid;
  const proposal::Charts charts = proposal::find_charts(ctx, labels);
  out.labels = Eigen::Map<const Eigen::VectorXi>(labels.data(), Eigen::Index(labels.size()));
  out.face_chart = Eigen::Map<const Eigen::VectorXi>(charts.face_chart.data(),
                                                     Eigen::Index(charts.face_chart.size()));
  out.charts = charts.count();
  for (int v = 0; v < int(V.rows()); ++v) out.corners += proposal::boundary_valence(ctx, labels, v) >= 3;
  timer.lap("validate");
  return out;
}

}  // namespace polycube
