// propose_layout: orientation -> graph-cut labeling -> topology repair -> straight arcs, again
// at other settings while the layout does not go through, or goes through with stretched arcs.
#include "proposal/proposal_internal.h"

#include "detail/stage_timer.h"
#include "detail/unit_scale.h"
#include "polycube/parameterization.h"
#include "polycube/solve.h"

#include <Eigen/Geometry>
#include <tbb/task_arena.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <deque>
#include <future>
#include <limits>

namespace polycube {

namespace {

using proposal::Context;

// The boundary-length weight at detail 0 (lengths in units of sqrt(total area)); a chart of
// relative size r survives the smoothness term roughly when r > 4 * weight / deviation cost.
constexpr double kSmoothnessAtZeroDetail = 0.02;
// Charts a handle needs at least: four walls around its tunnel and four around its bridge.
constexpr int kHandleCharts = 8;

// The minimum chart area at `detail` (see ProposalOptions::Repair::min_chart_area).
double min_chart_area(const ProposalOptions& options, double detail) {
  return options.repair.min_chart_area * 4.0 * (1.0 - detail) * (1.0 - detail);
}

// Straightened arcs are kept only if the layout stays valid with the same counts, and still
// embeds if it did.
void straighten(const Context& ctx, const ProposalOptions& options, bool embeds,
                std::vector<int>& labels) {
  LayoutGraph before;
  if (!proposal::validate_seams(ctx, proposal::chart_seams(ctx, labels), {}, &before).ok()) return;
  std::vector<int> trial = labels;
  if (proposal::straighten_arcs(ctx, before, trial, options.arcs) == 0) return;
  LayoutGraph after;
  if (!proposal::validate_seams(ctx, proposal::chart_seams(ctx, trial), {}, &after).ok()) return;
  if (after.num_nodes() != before.num_nodes() || after.num_patches() != before.num_patches())
    return;
  if (embeds && !proposal::embedding_problems(ctx, trial).ok()) return;
  labels.swap(trial);
}

// A layout goes through when it embeds as a valid polycube whose map is bijective (or, without
// the map check, when it embeds).
// s: solve() on p's seams (when p embeds).
void check_map(const ProposalOptions::Attempts& options, const Solution& s, const Heartbeat& heartbeat,
               Proposal& p) {
  if (!p.embeds || !options.check_map) {
    p.maps = p.embeds;
    return;
  }
  ParameterizationOptions po;
  po.relax.enabled = false;  // bijectivity is decided before the relaxation
  po.stop_at_first_fold = true;  // only the verdict is used
  po.untangle.heartbeat = heartbeat;
  p.map_report = parameterize(s, po).report;
  p.maps = p.map_report.ok();
}

// Names the handles of a mesh whose layout does not go through, ahead of the errors. An invalid
// layout: those too small for the charts a polycube tunnel needs at the proposal's detail (no
// relabeling lays them out, the mesh has to lose them: femur's two). A valid one: those within
// handle_hint_area, round which a valid layout often finds no polycube (elephant's tail and
// trunk). When none lies within that area, the search widens by doubling up to
// max_handle_hint_area: the smallest handles are the likeliest cause (helmet's two chin-guard
// handles, 3 and 7 % of its area, are named one after the other). fill_small_handles at
// p.fill_area fills exactly these (the same search).
void name_small_handles(const RowMatrixX3d& V, const RowMatrixX3i& F,
                        const ProposalOptions& options, Proposal& p) {
  const double tunnel_area = kHandleCharts * min_chart_area(options, p.detail);
  double area = p.valid ? options.handle_hint_area : tunnel_area;
  if (!(area > 0)) return;
  const Context ctx =
      proposal::make_context(V, F, p.rotation, options.locked_seams, options.labeling.sigma);
  p.small_handles = proposal::small_handles(ctx, area);
  while (p.small_handles.empty() && area < 1 && 2 * area <= options.max_handle_hint_area)  // 1: all
    p.small_handles = proposal::small_handles(ctx, area *= 2);
  if (p.small_handles.empty()) return;
  p.fill_area = area;
  const bool too_small = !p.valid && area == tunnel_area;
  Report report;
  for (const std::vector<int>& faces : p.small_handles) {
    double a = 0;
    for (int f : faces) a += ctx.area[f];
    char message[200];
    if (!too_small)
      std::snprintf(message, sizeof message,
                    "a handle of the mesh lies within %zu triangles (%.1f %% of the area); "
                    "filling the handles within %.3g %% may let the layout through",
                    faces.size(), 100 * a, 100 * area);
    else
      std::snprintf(message, sizeof message,
                    "a handle of the mesh lies within %zu triangles (%.1e of the area), too few "
                    "for the %d charts of a polycube tunnel", faces.size(), a, kHandleCharts);
    report.add({ErrorCode::PatchWithHandle, message, {}, {}, faces, {}, {}});
  }
  Report& led = !p.valid ? p.report : !p.embeds ? p.embedding_report : p.map_report;
  report.merge(led);
  led = std::move(report);
}

int rank(const Proposal& p) { return int(p.valid) + int(p.embeds) + int(p.maps); }

// How far the embedded polycube's outline is from the charts': the length-weighted mean of
// |ln(polycube length / mesh length)| over the arcs, the polycube scaled to the arcs' total mesh
// length. The map stretches a patch along each arc by that ratio, so a stretched layout maps
// with high distortion. Infinite when the layout does not embed. s: solve() on its seams.
double arc_stretch(const RowMatrixX3d& V, const Solution& s, const Proposal& p) {
  if (!p.embeds) return std::numeric_limits<double>::infinity();
  std::vector<double> mesh(s.graph.arcs.size(), 0.0);
  double mesh_total = 0, cube_total = 0;
  for (size_t a = 0; a < mesh.size(); ++a) {
    const std::vector<int>& chain = s.graph.arcs[a].vertices;
    for (size_t k = 0; k + 1 < chain.size(); ++k)
      mesh[a] += (V.row(chain[k + 1]) - V.row(chain[k])).norm();
    mesh_total += mesh[a];
    cube_total += std::abs(s.polycube.arc_lengths[Eigen::Index(a)]);
  }
  double sum = 0;
  for (size_t a = 0; a < mesh.size(); ++a)
    sum += mesh[a] * std::abs(std::log(std::abs(s.polycube.arc_lengths[Eigen::Index(a)]) *
                                       mesh_total / (cube_total * mesh[a])));
  return sum / mesh_total;
}

// One proposal in the frame R at one detail: labeling, repair, arcs, validation. `cancel` (or
// null) stops the repair, leaving a proposal nobody uses.
Proposal propose_once(const RowMatrixX3d& V, const RowMatrixX3i& F, const ProposalOptions& options,
                      const Eigen::Matrix3d& R, double detail, const std::atomic<bool>* cancel,
                      std::map<std::string, double>& time_ms) {
  Proposal out;
  out.rotation = R;
  out.detail = detail;
  detail::StageTimer timer(time_ms);
  const Context ctx = proposal::make_context(V, F, R, options.locked_seams, options.labeling.sigma);
  proposal::LabelingParams lp;
  lp.smoothness = options.labeling.smoothness * kSmoothnessAtZeroDetail * (1.0 - detail);
  lp.crease_width = options.labeling.crease_width;
  lp.max_cycles = options.labeling.max_cycles;
  lp.cancel = cancel;
  std::vector<int> labels = proposal::graph_cut_labels(ctx, lp);
  timer.lap("labeling");

  proposal::RepairParams rp;
  rp.max_rounds = options.repair.max_rounds;
  rp.min_chart_area = min_chart_area(options, detail);
  rp.max_embed_rounds = options.repair.max_embed_rounds;
  rp.cancel = cancel;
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

// The settings of the attempts in order: the first ladder, then the second (from `second` on),
// at most max_attempts in all. See ProposalOptions::Attempts.
struct Settings {
  std::vector<std::pair<double, Eigen::Matrix3d>> list;  // (detail, frame)
  size_t second = 0;
};

Settings attempt_settings(const ProposalOptions& options, double detail, const Eigen::Matrix3d& R) {
  const ProposalOptions::Attempts& a = options.attempts;
  const auto turned = [&](double degrees, int axis) -> Eigen::Matrix3d {
    return Eigen::AngleAxisd(degrees * std::acos(-1.0) / 180.0, Eigen::Vector3d::Unit(axis)).toRotationMatrix() * R;
  };
  Settings out;
  out.list.emplace_back(detail, R);
  for (size_t k = 0; k < std::max(a.detail_steps.size(), a.turn_degrees.size()); ++k) {
    if (k < a.detail_steps.size()) out.list.emplace_back(std::clamp(detail + a.detail_steps[k], 0.0, 1.0), R);
    if (k < a.turn_degrees.size() && !options.rotation)
      for (int axis = 0; axis < 3; ++axis) out.list.emplace_back(detail, turned(a.turn_degrees[k], axis));
  }
  out.second = out.list.size();
  if (!options.rotation)
    for (double step : a.more_details)
      for (double degrees : a.more_turns)
        for (int axis = 0; axis < 3; ++axis)
          out.list.emplace_back(std::clamp(detail + step, 0.0, 1.0), turned(degrees, axis));
  out.list.resize(std::min(out.list.size(), size_t(std::max(1, a.max_attempts))));
  out.second = std::min(out.second, out.list.size());
  return out;
}

// One attempt's layout: the proposal at one setting, and its arcs' stretch measured on the
// solution its map check takes.
struct Attempt {
  Proposal proposal;
  Solution solution;  // solve() on the seams (when they embed and are measured)
  double stretch = 0;
  double ms = 0;
  std::map<std::string, double> time_ms;
};

Attempt attempt(const RowMatrixX3d& V, const RowMatrixX3i& F, const ProposalOptions& options,
                double detail, const Eigen::Matrix3d& frame, const std::atomic<bool>& cancel) {
  const auto t0 = std::chrono::steady_clock::now();
  Attempt a;
  Proposal& p = a.proposal;
  p = propose_once(V, F, options, frame, detail, &cancel, a.time_ms);
  if (cancel) return a;
  detail::StageTimer map_timer(a.time_ms);
  const bool measured = options.attempts.max_stretch > 0 || options.attempts.check_map;
  if (p.embeds && measured) a.solution = solve(V, F, p.seams);
  a.stretch = options.attempts.max_stretch > 0 ? arc_stretch(V, a.solution, p) : 0.0;
  map_timer.lap("map");
  a.ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  return a;
}

// The attempts at `settings` in order until one goes through unstretched: the best proposal,
// with its attempt count and log. See ProposalOptions::Attempts.
Proposal run_attempts(const RowMatrixX3d& V, const RowMatrixX3i& F, const ProposalOptions& options,
                      const Settings& ladders, std::map<std::string, double>& time_ms) {
  const auto& settings = ladders.list;
  Proposal out;
  const size_t width = size_t(std::min(std::max(1, options.attempts.parallel),
                                       std::max(1, tbb::this_task_arena::max_concurrency())));
  // Layouts are built ahead of the map checks, which run one at a time in order (each runs its
  // patches in parallel, and a layout that goes through makes the later ones needless): the
  // first alone (it usually goes through, and others beside it would only slow it), then up to
  // `width` at once.
  std::atomic<bool> cancel{false};
  std::deque<std::future<Attempt>> ahead;
  // However the ladder ends (a layout that goes through, or an exception from `progress`), the
  // layouts still being built stop and are waited for.
  struct StopAhead {
    std::atomic<bool>& cancel;
    std::deque<std::future<Attempt>>& ahead;
    ~StopAhead() {
      cancel = true;
      ahead.clear();
    }
  } stop_ahead{cancel, ahead};
  size_t launched = 0;
  int tried = 0;
  std::vector<ProposalAttempt> log;
  double kept_stretch = 0;  // arc_stretch of `out`
  for (size_t k = 0; k < settings.size(); ++k) {
    // The second ladder only when nothing went through and a layout was valid (none is built
    // ahead before that is known).
    if (k == ladders.second && (out.maps || !out.valid)) break;
    const size_t ladder_end = k < ladders.second ? ladders.second : settings.size();
    for (; launched < ladder_end && launched < k + (k == 0 ? 1 : width); ++launched)
      ahead.push_back(std::async(std::launch::async, [&, setting = settings[launched]] {
        return attempt(V, F, options, setting.first, setting.second, cancel);
      }));
    if (options.attempts.progress.can_cancel())  // Cancelled: stop_ahead stops the attempts
      while (ahead.front().wait_for(std::chrono::milliseconds(100)) != std::future_status::ready)
        options.attempts.progress(tried, int(ladder_end));
    Attempt a = ahead.front().get();
    ahead.pop_front();
    Proposal& p = a.proposal;
    ++tried;
    detail::StageTimer map_timer(a.time_ms);
    const auto t0 = std::chrono::steady_clock::now();
    // Past a layout that goes through, only one with less stretch is worth its map check.
    const bool checked = !out.maps || a.stretch < kept_stretch;
    if (checked) check_map(options.attempts, a.solution, Heartbeat(options.attempts.progress, tried, int(ladder_end)), p);
    map_timer.lap("map");
    a.ms += std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
    for (const auto& [stage, ms] : a.time_ms) time_ms[stage] += ms;
    log.push_back({p.detail, p.rotation, p.charts, p.valid, p.embeds, checked, p.maps, a.stretch, a.ms});
    if (options.attempts.progress) options.attempts.progress(tried, int(ladder_end));
    // Both going through: p, checked, is the less stretched.
    if (checked && (tried == 1 || rank(p) > rank(out) || (p.maps && out.maps))) {
      out = std::move(p);
      kept_stretch = a.stretch;
    }
    if (out.maps && !(kept_stretch > options.attempts.max_stretch)) break;
  }
  out.attempts = tried;
  out.attempt_log = std::move(log);
  return out;
}

}  // namespace

Proposal propose_layout(const RowMatrixX3d& V, const RowMatrixX3i& input,
                        const ProposalOptions& options) {
  // At unit scale: nothing the proposal returns is in world units.
  if (const int k = detail::unit_exponent(V, input)) return propose_layout(detail::scaled(V, k), input, options);
  std::map<std::string, double> time_ms;
  detail::StageTimer timer(time_ms);
  Report mesh = proposal::check_closed_mesh(V, input, options.locked_seams);
  if (!(options.detail >= 0 && options.detail <= 1) || options.attempts.max_attempts < 1)
    mesh.add({ErrorCode::InvalidArgument, "detail must be in [0, 1] and attempts >= 1", {}, {}, {}, {}, {}});
  timer.lap("check");
  if (!mesh.ok()) {
    Proposal out;
    out.report = std::move(mesh);
    out.time_ms = time_ms;
    return out;
  }
  const RowMatrixX3i F = outward_faces(V, input);
  const Eigen::Matrix3d R = options.rotation ? *options.rotation
                                             : proposal::most_axis_aligned_rotation(triangle_area_vectors(V, F));
  timer.lap("orientation");
  const auto settings = attempt_settings(options, options.detail, R);
  Proposal out = run_attempts(V, F, options, settings, time_ms);
  if (!out.maps) {
    detail::StageTimer handle_timer(time_ms);
    name_small_handles(V, F, options, out);
    handle_timer.lap("handles");
  }
  out.time_ms = time_ms;
  out.reoriented = faces_inward(V, input);
  return out;
}

}  // namespace polycube
