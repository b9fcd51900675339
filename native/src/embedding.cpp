#include "polycube/embedding.h"

#include "detail/difference_qp.h"
#include "detail/unit_scale.h"
#include "frame_fit.h"
#include "polycube/polycube.h"
#include "validity.h"

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <limits>
#include <map>
#include <optional>
#include <set>
#include <sstream>
#include <tuple>

namespace polycube {

using detail::DifferenceRow;
using detail::MeshSummary;

RowMatrixX3d Frame::to_local(const RowMatrixX3d& world) const {
  // local = R^T (world - t) / s, on row vectors.
  return ((world.rowwise() - translation.transpose()) * rotation) / scale;
}

RowMatrixX3d Frame::to_world(const RowMatrixX3d& local) const {
  return ((local * rotation.transpose()) * scale).rowwise() + translation.transpose();
}

Eigen::Matrix4d Frame::matrix() const {
  Eigen::Matrix4d m = Eigen::Matrix4d::Identity();
  m.topLeftCorner<3, 3>() = scale * rotation;
  m.topRightCorner<3, 1>() = translation;
  return m;
}

Frame Frame::scaled(int exponent) const {
  Frame out = *this;
  out.scale = std::ldexp(scale, exponent);
  out.translation = translation.unaryExpr([exponent](double x) { return std::ldexp(x, exponent); });
  return out;
}

namespace {

// Translation the area-weighted centroid, scale detail::frame_scale.
Frame similarity(const RowMatrixX3d& V, const std::vector<int>& loose, const Eigen::Vector3d& centroid,
                 const Eigen::Matrix3d& R) {
  return {R, detail::frame_scale(V, loose, centroid, R), centroid};
}

Eigen::VectorXd triangle_areas(const RowMatrixX3d& V, const RowMatrixX3i& F) {
  return 0.5 * triangle_area_vectors(V, F).rowwise().norm();
}

// ============================================================================================
// Targets and constraints
// ============================================================================================

// DifferenceRow::tag of the rows that are no arc's: the user's separations, the degeneracy
// loop's repairs of contacts and of faces whose loops do not nest.
constexpr int kUserRow = -1, kContactRow = -2, kNestingRow = -3;

struct Problem {
  Eigen::VectorXd targets, weights;         // #P
  Eigen::VectorXd spread;                   // #P RMS distance of each patch's samples to its plane
  double residual = 0;                      // energy of the best planes: E = residual + sum w (o-t)^2
  std::array<std::vector<int>, 3> patches;  // per axis, patch ids
  std::vector<int> slot;                    // #P index within its axis
  std::array<std::vector<DifferenceRow>, 3> rows;  // per axis, in slots; tag = arc or k*Row
  std::vector<double> floors;  // #A lower bound of each arc's sign row (length_floor)
  ValidityOptions minimums;    // per arc and per patch (EmbeddingOptions::min_length_floor)
};

void fit_targets(const LayoutGraph& graph, const ShapeSpace& space, const RowMatrixX3d& local,
                 const RowMatrixX3i& F, EmbeddingOptions::Energy energy, Problem& pb) {
  const int P = graph.num_patches();
  pb.targets = Eigen::VectorXd::Zero(P);
  pb.weights = Eigen::VectorXd::Zero(P);
  // Each patch's samples (coordinate along its normal axis, weight); the least-squares plane
  // of fixed normal passes through their weighted mean, and what it leaves is the residual.
  auto each_sample = [&](auto&& visit) {
    if (energy == EmbeddingOptions::Energy::PatchPlanes) {
      const Eigen::VectorXd area = triangle_areas(local, F);
      for (int f = 0; f < F.rows(); ++f) {
        const int p = graph.face_patch[f], a = space.patch_axis[p];
        visit(p, (local(F(f, 0), a) + local(F(f, 1), a) + local(F(f, 2), a)) / 3, area[f]);
      }
    } else {
      for (int p = 0; p < P; ++p)
        for (const Loop& loop : graph.patches[p].loops)
          for (int n : loop.nodes) visit(p, local(graph.nodes[n], space.patch_axis[p]), 1.0);
    }
  };
  each_sample([&](int p, double x, double w) {
    pb.targets[p] += w * x;
    pb.weights[p] += w;
  });
  pb.targets = pb.targets.cwiseQuotient(pb.weights);
  Eigen::VectorXd residual = Eigen::VectorXd::Zero(P);
  each_sample([&](int p, double x, double w) { residual[p] += w * (x - pb.targets[p]) * (x - pb.targets[p]); });
  pb.residual = residual.sum();
  pb.spread = residual.cwiseQuotient(pb.weights).cwiseSqrt();
}

// Each arc's length along the mesh path.
Eigen::VectorXd arc_path_lengths(const LayoutGraph& graph, const RowMatrixX3d& local) {
  Eigen::VectorXd along = Eigen::VectorXd::Zero(graph.num_arcs());
  for (int a = 0; a < graph.num_arcs(); ++a) {
    const std::vector<int>& path = graph.arcs[a].vertices;
    for (size_t k = 0; k + 1 < path.size(); ++k)
      along[a] += (local.row(path[k + 1]) - local.row(path[k])).norm();
  }
  return along;
}

// The rule of EmbeddingOptions::min_length_floor: features of the mesh (straight arcs, flat
// patches) keep a minimum that follows their size, everything else min_length.
ValidityOptions feature_minimums(const LayoutGraph& graph, const ShapeSpace& space,
                                 const RowMatrixX3d& local, const Eigen::VectorXd& along,
                                 const Problem& pb, const EmbeddingOptions& o) {
  const auto feature = [&](double size) {
    return std::clamp(o.feature_fraction * size, o.min_length_floor, o.min_length);
  };
  ValidityOptions m;
  m.min_length = o.min_length;
  m.arc_min_lengths.assign(graph.num_arcs(), o.min_length);
  for (int a = 0; a < graph.num_arcs(); ++a) {
    const int axis = space.arc_axis[a];
    const Arc& arc = graph.arcs[a];
    const double e = std::abs(local(graph.nodes[arc.v], axis) - local(graph.nodes[arc.u], axis));
    if (e > 0 && along[a] - e <= o.feature_tolerance * along[a]) m.arc_min_lengths[a] = feature(e);
  }
  // Per axis the sorted mesh planes; a patch's nearest other plane beyond the floor.
  std::array<std::vector<double>, 3> levels;
  for (int p = 0; p < graph.num_patches(); ++p) levels[space.patch_axis[p]].push_back(pb.targets[p]);
  for (auto& l : levels) std::sort(l.begin(), l.end());
  m.patch_gaps.assign(graph.num_patches(), o.min_length);
  for (int p = 0; p < graph.num_patches(); ++p) {
    const std::vector<double>& l = levels[space.patch_axis[p]];
    const double t = pb.targets[p];
    double d = std::numeric_limits<double>::infinity();
    if (auto up = std::upper_bound(l.begin(), l.end(), t + o.min_length_floor); up != l.end())
      d = *up - t;
    if (auto down = std::lower_bound(l.begin(), l.end(), t - o.min_length_floor); down != l.begin())
      d = std::min(d, t - *std::prev(down));
    if (std::isfinite(d) && pb.spread[p] <= o.feature_tolerance * d) m.patch_gaps[p] = feature(d);
  }
  return m;
}

void add_row(Problem& pb, const ShapeSpace& space, int i, int j, double lower, bool equal,
             int tag) {
  pb.rows[space.patch_axis[i]].push_back({pb.slot[i], pb.slot[j], lower, equal, tag});
}

// Each arc keeps the sign it has on the mesh, at least its minimum long, unless prescribed; its
// length floor comes in once the signs agree (raise_floors).
void arc_rows(const LayoutGraph& graph, const ShapeSpace& space, const RowMatrixX3d& local,
              const Eigen::VectorXd& along, const EmbeddingOptions& options, Problem& pb) {
  std::vector<char> prescribed(graph.num_arcs(), 0);
  for (const ArcLength& l : options.lengths) prescribed[l.arc] = 1;
  const std::vector<double>& minimum = pb.minimums.arc_min_lengths;
  pb.floors = minimum;
  for (int a = 0; a < graph.num_arcs(); ++a) {
    const Arc& arc = graph.arcs[a];
    const int axis = space.arc_axis[a];
    const int pu = space.node_patch(arc.u, axis), pv = space.node_patch(arc.v, axis);
    if (prescribed[a]) continue;
    const double mesh = local(graph.nodes[arc.v], axis) - local(graph.nodes[arc.u], axis);
    pb.floors[a] = std::max(minimum[a], std::min(options.length_floor * along[a], std::abs(mesh)));
    if (mesh >= 0) add_row(pb, space, pv, pu, minimum[a], false, a);
    else add_row(pb, space, pu, pv, minimum[a], false, a);
  }
  for (const ArcLength& l : options.lengths) {
    const Arc& arc = graph.arcs[l.arc];
    const int axis = space.arc_axis[l.arc];
    add_row(pb, space, space.node_patch(arc.v, axis), space.node_patch(arc.u, axis), l.length,
            true, l.arc);
  }
  for (const Difference& d : options.separations)
    add_row(pb, space, d.i, d.j, d.lower, false, kUserRow);
}

Problem make_problem(const LayoutGraph& graph, const ShapeSpace& space, const RowMatrixX3d& local,
                     const RowMatrixX3i& F, const EmbeddingOptions& options) {
  Problem pb;
  pb.slot.resize(graph.num_patches());
  for (int p = 0; p < graph.num_patches(); ++p) {
    auto& list = pb.patches[space.patch_axis[p]];
    pb.slot[p] = int(list.size());
    list.push_back(p);
  }
  fit_targets(graph, space, local, F, options.energy, pb);
  const Eigen::VectorXd along = arc_path_lengths(graph, local);
  // From the mesh's planes, also when fitting to target_offsets.
  pb.minimums = feature_minimums(graph, space, local, along, pb, options);
  if (options.target_offsets) pb.targets = *options.target_offsets, pb.residual = 0;
  arc_rows(graph, space, local, along, options, pb);
  return pb;
}

detail::DifferenceQP axis_qp(const Problem& pb, int axis) {
  detail::DifferenceQP qp;
  const auto& ps = pb.patches[axis];
  qp.targets.resize(ps.size());
  qp.weights.resize(ps.size());
  for (size_t k = 0; k < ps.size(); ++k) {
    qp.targets[k] = pb.targets[ps[k]];
    qp.weights[k] = pb.weights[ps[k]];
  }
  qp.rows = pb.rows[axis];
  return qp;
}

Error infeasible(const Problem& pb, int axis, const std::vector<int>& cycle) {
  Error e{ErrorCode::InfeasibleConstraints, {}, {}, {}, {}, {}, {}};
  std::set<int> patches, arcs;
  for (int r : cycle) {
    const DifferenceRow& row = pb.rows[axis][r];
    patches.insert(pb.patches[axis][row.i]);
    patches.insert(pb.patches[axis][row.j]);
    if (row.tag >= 0) arcs.insert(row.tag);
  }
  e.patches.assign(patches.begin(), patches.end());
  e.arcs.assign(arcs.begin(), arcs.end());
  std::ostringstream msg;
  msg << "sign, length and separation constraints along axis " << "xyz"[axis]
      << " contradict each other around a cycle of " << cycle.size() << " constraints";
  e.message = msg.str();
  return e;
}

// Lowers the arc rows of a positive cycle that ask for more than their arc's minimum (their
// length floor) back to it. False when the cycle has none.
bool drop_floors(const std::vector<int>& cycle, const std::vector<double>& minimum,
                 std::vector<DifferenceRow>& rows) {
  bool dropped = false;
  for (int r : cycle)
    if (rows[r].tag >= 0 && !rows[r].equal && rows[r].lower > minimum[rows[r].tag]) {
      rows[r].lower = minimum[rows[r].tag];
      dropped = true;
    }
  return dropped;
}

// The positive cycle of `rows` (n patches) left once every positive cycle found has had its
// length floors lowered; empty when the rows are feasible.
std::vector<int> cycle_after_dropping_floors(int n, const std::vector<double>& minimum,
                                             std::vector<DifferenceRow>& rows) {
  std::vector<int> cycle;
  while (!(cycle = detail::positive_cycle(n, rows)).empty() && drop_floors(cycle, minimum, rows)) {
  }
  return cycle;
}

// Once the signs agree, each arc's row (not turned) asks for its floor; floors that close a
// positive cycle drop back (the rows at the minimums are feasible, so each cycle has one).
// False if a positive cycle is left all the same.
bool raise_floors(Problem& pb, int axis, const std::vector<int>& turned) {
  std::vector<DifferenceRow>& rows = pb.rows[axis];
  for (DifferenceRow& row : rows)
    if (row.tag >= 0 && !row.equal &&
        std::find(turned.begin(), turned.end(), row.tag) == turned.end())
      row.lower = pb.floors[row.tag];
  return cycle_after_dropping_floors(int(pb.patches[axis].size()), pb.minimums.arc_min_lengths,
                                     rows).empty();
}

// Turns around the arc of a positive cycle whose mesh direction is least certain (its ends most
// nearly level along its axis, within `tolerance`): on a curved or noisy mesh a short arc's
// direction is a guess. False when no arc of the cycle may turn.
bool turn_weakest_arc(const LayoutGraph& graph, const RowMatrixX3d& local, int axis,
                      const std::vector<int>& cycle, double tolerance, std::vector<int>& turned,
                      Problem& pb) {
  int best = -1;
  double best_rise = tolerance;
  for (int r : cycle) {
    const DifferenceRow& row = pb.rows[axis][r];
    if (row.tag < 0 || row.equal ||
        std::find(turned.begin(), turned.end(), row.tag) != turned.end())
      continue;
    const Arc& arc = graph.arcs[row.tag];
    const double rise = std::abs(local(graph.nodes[arc.v], axis) - local(graph.nodes[arc.u], axis));
    if (rise < best_rise) best_rise = rise, best = r;
  }
  if (best < 0) return false;
  DifferenceRow& row = pb.rows[axis][best];
  std::swap(row.i, row.j);
  turned.push_back(row.tag);
  return true;
}

// ============================================================================================
// Degeneracy repair (Sec. 5.2): keep the side the mesh suggests
// ============================================================================================

using Candidate = std::vector<Difference>;

// Every patch of `above` beyond every patch of `below`, by the smaller gap of the two (#P gaps).
Candidate beyond(const std::vector<int>& below, const std::vector<int>& above,
                 const std::vector<double>& gaps) {
  Candidate c;
  for (int b : below)
    for (int a : above)
      if (a != b) c.push_back({a, b, std::min(gaps[a], gaps[b])});
  return c;
}

std::vector<int> corner_patches(const LayoutGraph& graph, const ShapeSpace& space, int face,
                                int axis, int except) {
  std::set<int> out;
  for (const Loop& loop : graph.patches[face].loops)
    for (int n : loop.nodes) out.insert(space.node_patch(n, axis));
  out.erase(except);
  return {out.begin(), out.end()};
}

// Penetrating perpendicular faces: one of them entirely on one side of the other's plane.
std::vector<Candidate> perpendicular_fixes(const LayoutGraph& graph, const ShapeSpace& space,
                                           int p, int q, const std::vector<double>& gaps) {
  std::vector<Candidate> out;
  for (auto [f, g] : {std::pair{p, q}, std::pair{q, p}}) {
    const std::vector<int> others = corner_patches(graph, space, g, space.patch_axis[f], f);
    if (others.empty()) continue;
    out.push_back(beyond({f}, others, gaps));
    out.push_back(beyond(others, {f}, gaps));
  }
  return out;
}

// Two arcs of one face that meet: move one past the other's ends, or apart if collinear.
std::vector<Candidate> arc_fixes(const LayoutGraph& graph, const ShapeSpace& space,
                                 const detail::ArcContact& c, const std::vector<double>& gaps) {
  const Arc &a = graph.arcs[c.a], &b = graph.arcs[c.b];
  const int xa = space.arc_axis[c.a], xb = space.arc_axis[c.b];
  auto ends = [&](const Arc& arc, int axis) {
    return std::vector<int>{space.node_patch(arc.u, axis), space.node_patch(arc.v, axis)};
  };
  auto at = [&](const Arc& arc, int axis) { return space.node_patch(arc.u, axis); };
  std::vector<Candidate> out;
  if (xa != xb) {
    out.push_back(beyond(ends(a, xa), {at(b, xa)}, gaps));
    out.push_back(beyond({at(b, xa)}, ends(a, xa), gaps));
    out.push_back(beyond(ends(b, xb), {at(a, xb)}, gaps));
    out.push_back(beyond({at(a, xb)}, ends(b, xb), gaps));
  } else {
    const int across = 3 - xa - space.patch_axis[c.patch];
    if (at(a, across) != at(b, across)) {
      out.push_back(beyond({at(a, across)}, {at(b, across)}, gaps));
      out.push_back(beyond({at(b, across)}, {at(a, across)}, gaps));
    }
    out.push_back(beyond(ends(a, xa), ends(b, xa), gaps));
    out.push_back(beyond(ends(b, xa), ends(a, xa), gaps));
  }
  return out;
}

// Patches of `axis` at the nodes of one loop: their offsets give the loop's extent.
std::vector<int> loop_patches(const ShapeSpace& space, const Loop& loop, int axis) {
  std::set<int> out;
  for (int n : loop.nodes) out.insert(space.node_patch(n, axis));
  return {out.begin(), out.end()};
}

// A face whose loops do not nest, as lists of candidates (one is taken from each): per in-plane
// axis, every hole within the extent of the outer loop (the mesh's, loops[0]) between its
// lowest and highest patch by `rank` (the targets, or the offsets, which keep every arc's sign);
// every two holes whose extents overlap now, apart along one in-plane axis. Sufficient where
// the loops are rectangles, a push the right way otherwise.
std::vector<std::vector<Candidate>> nesting_fixes(const LayoutGraph& graph, const ShapeSpace& space,
                                                  const Eigen::VectorXd& rank, const Eigen::VectorXd& offsets,
                                                  int face, const std::vector<double>& gaps) {
  const std::vector<Loop>& loops = graph.patches[face].loops;
  const int axis = space.patch_axis[face];
  const std::array<int, 2> plane{(axis + 1) % 3, (axis + 2) % 3};
  const auto by_rank = [&](int a, int b) { return rank[a] < rank[b]; };
  const auto by_offset = [&](int a, int b) { return offsets[a] < offsets[b]; };
  const auto extent = [&](const std::vector<int>& ps) {  // now
    return std::pair(offsets[*std::min_element(ps.begin(), ps.end(), by_offset)],
                     offsets[*std::max_element(ps.begin(), ps.end(), by_offset)]);
  };
  std::array<std::pair<int, int>, 2> outer;  // per in-plane axis: its lowest, highest patch
  for (int k = 0; k < 2; ++k) {
    const std::vector<int> ps = loop_patches(space, loops[0], plane[k]);
    outer[k] = {*std::min_element(ps.begin(), ps.end(), by_rank),
                *std::max_element(ps.begin(), ps.end(), by_rank)};
  }
  std::vector<std::vector<Candidate>> out;
  for (size_t h = 1; h < loops.size(); ++h)
    for (int k = 0; k < 2; ++k) {
      const std::vector<int> hole = loop_patches(space, loops[h], plane[k]);
      Candidate inside = beyond({outer[k].first}, hole, gaps);
      const Candidate below_top = beyond(hole, {outer[k].second}, gaps);
      inside.insert(inside.end(), below_top.begin(), below_top.end());
      out.push_back({inside});
    }
  for (size_t i = 1; i < loops.size(); ++i)
    for (size_t j = i + 1; j < loops.size(); ++j) {
      std::vector<Candidate> apart;
      bool overlap = true;
      for (int x : plane) {
        const std::vector<int> a = loop_patches(space, loops[i], x);
        const std::vector<int> b = loop_patches(space, loops[j], x);
        const auto [alo, ahi] = extent(a);
        const auto [blo, bhi] = extent(b);
        overlap = overlap && alo < bhi && blo < ahi;
        apart.push_back(beyond(a, b, gaps));
        apart.push_back(beyond(b, a, gaps));
      }
      if (overlap) out.push_back(apart);
    }
  return out;
}

double violation(const Candidate& c, const Eigen::VectorXd& targets) {
  double v = 0.0;
  for (const Difference& d : c) v += std::max(0.0, d.lower - (targets[d.i] - targets[d.j]));
  return v;
}

// How the degeneracy loop chooses. The plain greedy rounds first (what the proposal's repairs
// are tuned to), then, where those fail, rounds that wait for pending fixes, then rounds in
// which contact repairs give way to nesting, without and with waiting.
struct RepairRules {
  // A candidate already present in part from this round (not solved yet) counts as the fix, so
  // that two defects with one cause (the two faces of one bump, say) take one repair, not the
  // pending one and the next best, which the mesh contradicts more.
  bool pending_fixes = false;
  // The sides of contacts follow the targets, which can put a hole's face beyond the face of
  // its outer loop (scattered targets, sliders): a nesting fix that such contact repairs make
  // infeasible drops them (their contacts come back, to be repaired the other way), and the
  // extremes of the outer loop come from the offsets, not the targets (which may contradict its
  // arcs). The graph says which loop is outer; the targets only say where faces are.
  bool nesting_first = false;
};

// Per axis, the longest paths of its rows and of the same rows with every arc at its minimum
// (its length floor dropped), so that a candidate is taken, or refused, for what it changes:
// only one that needs floors lowered runs the passes over every row that decide which.
struct AxisPotentials {
  detail::DifferencePotential rows, floorless;
};

// The repair rows added so far, in patch ids, with the round that added each.
struct Repairs {
  int round = 0;  // the current one
  RepairRules rules;
  std::map<std::tuple<int, int>, int> used;
  std::array<std::optional<AxisPotentials>, 3> potential;  // this round's, made on first use
};

// `rows` with every arc row at its minimum (#A), as if all length floors had been dropped.
std::vector<DifferenceRow> floorless(std::vector<DifferenceRow> rows, const std::vector<double>& minimum) {
  for (DifferenceRow& r : rows)
    if (r.tag >= 0 && !r.equal) r.lower = minimum[r.tag];
  return rows;
}

// The contact repairs among `cycle` (numbers of rows), removed from `rows` (patch ids).
Candidate drop_contact_rows(const std::vector<int>& cycle, const std::vector<int>& patches,
                            std::vector<DifferenceRow>& rows) {
  Candidate dropped;
  std::vector<char> drop(rows.size(), 0);
  for (int r : cycle)
    if (rows[r].tag == kContactRow && !drop[r])
      drop[r] = 1, dropped.push_back({patches[rows[r].i], patches[rows[r].j], rows[r].lower});
  size_t kept = 0;
  for (size_t r = 0; r < rows.size(); ++r)
    if (!drop[r]) rows[kept++] = rows[r];
  rows.resize(kept);
  return dropped;
}

// Adds `added` (rows of `axis`, tagged kContactRow or kNestingRow) to pb.rows when they keep
// them feasible: length floors give way (cycle_after_dropping_floors decides which), and with
// RepairRules::nesting_first contact repairs give way to nesting rows (listed in `dropped`).
// The rows are feasible with all floors dropped or not at all, so that test is incremental.
bool add_if_feasible(const std::vector<DifferenceRow>& added, int axis, Problem& pb,
                     Repairs& repairs, Candidate& dropped) {
  std::vector<DifferenceRow>& rows = pb.rows[axis];
  const int n = int(pb.patches[axis].size());
  const std::vector<double>& minimum = pb.minimums.arc_min_lengths;
  std::optional<AxisPotentials>& potential = repairs.potential[axis];
  if (!potential) potential.emplace(AxisPotentials{{n, rows}, {n, floorless(rows, minimum)}});
  rows.insert(rows.end(), added.begin(), added.end());
  if (potential->rows.add(added)) {
    if (!potential->floorless.add(added)) potential->floorless = {n, floorless(rows, minimum)};
    return true;
  }
  const std::vector<DifferenceRow> before(rows.begin(), rows.end() - added.size());
  std::vector<int> cycle;
  bool feasible = potential->floorless.add(added, &cycle);
  Candidate gave_way;
  while (!feasible && added[0].tag == kNestingRow && repairs.rules.nesting_first) {
    const Candidate more = drop_contact_rows(cycle, pb.patches[axis], rows);
    if (more.empty()) break;
    gave_way.insert(gave_way.end(), more.begin(), more.end());
    const std::vector<DifferenceRow> kept(rows.begin(), rows.end() - added.size());
    potential->floorless = {n, floorless(kept, minimum)};
    feasible = potential->floorless.add(added, &cycle);
  }
  if (!feasible || !cycle_after_dropping_floors(n, minimum, rows).empty()) {
    rows = before;
    if (!gave_way.empty()) potential.reset();
    else if (feasible) potential->floorless.undo();
    return false;
  }
  potential->rows = {n, rows};
  dropped = std::move(gave_way);
  return true;
}

// Adds the candidate (of rows tagged `tag`) the mesh violates least among those keeping the
// constraints feasible. Returns the rows added (empty if every candidate was already present or
// infeasible, or one is pending) and in `dropped` the contact repairs that gave way to them.
Candidate choose_fix(std::vector<Candidate> candidates, int tag, const ShapeSpace& space,
                     Problem& pb, Repairs& repairs, Candidate& dropped) {
  std::stable_sort(candidates.begin(), candidates.end(),
                   [&](const Candidate& x, const Candidate& y) {
                     return violation(x, pb.targets) < violation(y, pb.targets);
                   });
  for (const Candidate& c : candidates) {
    Candidate fresh;
    bool pending = false;
    for (const Difference& d : c) {
      const auto it = repairs.used.find({d.i, d.j});
      if (it == repairs.used.end()) fresh.push_back(d);
      else pending |= it->second == repairs.round;
    }
    if (fresh.empty()) {
      if (pending && repairs.rules.pending_fixes) return {};
      continue;
    }
    const int axis = space.patch_axis[fresh[0].i];
    std::vector<DifferenceRow> added;
    for (const Difference& d : fresh) added.push_back({pb.slot[d.i], pb.slot[d.j], d.lower, false, tag});
    if (!add_if_feasible(added, axis, pb, repairs, dropped)) continue;
    for (const Difference& d : dropped) repairs.used.erase({d.i, d.j});
    for (const Difference& d : fresh) repairs.used[{d.i, d.j}] = repairs.round;
    return fresh;
  }
  return {};
}

// ============================================================================================
// One colour permutation and frame
// ============================================================================================

struct Setup {
  std::array<int, 3> permutation{0, 1, 2};
  Coloring coloring;
  ShapeSpace space;
  Frame frame;
};

// unnested: set when a round met a face whose loops do not nest (RepairRules::nesting_first
// changes nothing in rounds that meet none).
EmbeddingResult solve_setup(const LayoutGraph& graph, const Setup& setup, const RowMatrixX3d& V,
                            const RowMatrixX3i& F, const EmbeddingOptions& options,
                            const RepairRules& rules, bool& unnested) {
  EmbeddingResult result;
  Embedding& em = result.embedding;
  em.permutation = setup.permutation;
  em.coloring = setup.coloring;
  em.space = setup.space;
  em.frame = setup.frame;
  const ShapeSpace& space = em.space;
  const RowMatrixX3d local = em.frame.to_local(V);
  Problem pb = make_problem(graph, space, local, F, options);
  em.targets = pb.targets;
  em.weights = pb.weights;
  em.offsets = pb.targets;
  Repairs repairs;
  repairs.rules = rules;

  em.validity = pb.minimums;
  const std::vector<double>& gaps = pb.minimums.patch_gaps;
  detail::ValidityDetail check;
  // Axes whose rows changed since their last solve. The three QPs are independent, so an axis
  // no repair touched keeps the offsets it has (its rows were feasible when last checked).
  std::array<bool, 3> changed{true, true, true};
  for (em.rounds = 1;; ++em.rounds) {
    for (int axis = 0; axis < 3; ++axis) {
      if (!changed[axis]) continue;
      const int n = int(pb.patches[axis].size());
      std::vector<int> cycle;
      while (!(cycle = detail::positive_cycle(n, pb.rows[axis])).empty() &&
             turn_weakest_arc(graph, local, axis, cycle, options.sign_tolerance, em.arcs_turned, pb)) {
      }
      if (!cycle.empty()) {
        result.report.add(infeasible(pb, axis, cycle));
        return result;
      }
      // A cycle the floors left (none by raise_floors' argument) is checked again next round.
      changed[axis] = em.rounds == 1 && !raise_floors(pb, axis, em.arcs_turned);
      const detail::DifferenceQP qp = axis_qp(pb, axis);
      const auto t0 = std::chrono::steady_clock::now();
      const Eigen::VectorXd x = detail::solve_difference_qp(qp).x;
      em.qp_ms += std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
      for (size_t k = 0; k < pb.patches[axis].size(); ++k) em.offsets[pb.patches[axis][k]] = x[k];
    }
    check = detail::check_validity_detail(graph, space, em.offsets, pb.minimums);
    if (check.validity.valid || em.rounds >= options.max_rounds) break;
    bool added = false;
    repairs.round = em.rounds;
    repairs.potential = {};  // the rows changed since the last round's repairs
    auto take = [&](const std::vector<Candidate>& candidates, int tag = kContactRow) {
      Candidate dropped;
      for (const Difference& d : choose_fix(candidates, tag, space, pb, repairs, dropped)) {
        em.separations_added.push_back(d);
        changed[space.patch_axis[d.i]] = true;
        added = true;
      }
      for (const Difference& d : dropped) {
        auto& list = em.separations_added;
        const auto it = std::find_if(list.begin(), list.end(), [&](const Difference& e) { return e.i == d.i && e.j == d.j; });
        if (it != list.end()) list.erase(it);
        changed[space.patch_axis[d.i]] = true;
      }
    };
    for (const auto& [p, q] : check.validity.touching_faces) {
      if (space.patch_axis[p] == space.patch_axis[q]) {
        // Coplanar: the order of their mesh planes.
        const bool p_up = pb.targets[p] >= pb.targets[q];
        take({beyond({p_up ? q : p}, {p_up ? p : q}, gaps)});
      } else {
        take(perpendicular_fixes(graph, space, p, q, gaps));
      }
    }
    for (const detail::ArcContact& c : check.arc_contacts)
      take(arc_fixes(graph, space, c, gaps));
    unnested |= !check.unnested_faces.empty();
    for (int f : check.unnested_faces)
      for (const std::vector<Candidate>& fixes :
           nesting_fixes(graph, space, rules.nesting_first ? em.offsets : pb.targets, em.offsets, f, gaps))
        take(fixes, kNestingRow);
    if (!added) break;
  }
  em.energy = pb.residual + (em.offsets - em.targets).cwiseAbs2().dot(em.weights);
  if (!check.validity.valid) result.report.merge(check.validity.report);
  result.validity = std::move(check.validity);
  return result;
}

// Lengths, gaps and offsets beyond this many diagonals are refused: no shape is that far from
// its mesh, and the QP's tolerances would lose the rest.
constexpr double kMaxLocal = 1e3;

std::optional<Error> invalid_options(const LayoutGraph& graph, const Coloring& coloring,
                                     const EmbeddingOptions& o) {
  auto bad = [](const std::string& what) {
    return Error{ErrorCode::InvalidArgument, what, {}, {}, {}, {}, {}};
  };
  // Local units: the diagonal is 1, so an arc or gap beyond it cannot be meant (and inf or
  // 1e308 reach the QP solver as non-numbers).
  if (!(o.min_length > 0 && o.min_length <= 1)) return bad("min_length must be in (0, 1]");
  if (!(o.sign_tolerance >= 0 && o.sign_tolerance <= 1)) return bad("sign_tolerance must be in [0, 1]");
  if (!(o.length_floor >= 0 && o.length_floor <= 1)) return bad("length_floor must be in [0, 1]");
  if (!(o.min_length_floor > 0 && o.min_length_floor <= o.min_length))
    return bad("min_length_floor must be in (0, min_length]");
  if (!(o.feature_fraction > 0 && o.feature_fraction <= 1))
    return bad("feature_fraction must be in (0, 1]");
  if (!(o.feature_tolerance >= 0)) return bad("feature_tolerance must be >= 0");
  for (const ArcLength& l : o.lengths)
    if (l.arc < 0 || l.arc >= graph.num_arcs() || !(std::abs(l.length) <= kMaxLocal))
      return bad("prescribed length names no arc or is beyond " + std::to_string(kMaxLocal) +
                 " diagonals: arc " + std::to_string(l.arc));
  for (const Difference& d : o.separations)
    if (d.i < 0 || d.j < 0 || d.i >= graph.num_patches() || d.j >= graph.num_patches() ||
        coloring.patch_axis[d.i] != coloring.patch_axis[d.j] || !(std::abs(d.lower) <= kMaxLocal))
      return bad("separation needs two patches of one axis: " + std::to_string(d.i) + ", " +
                 std::to_string(d.j));
  if (o.target_offsets && (o.target_offsets->size() != graph.num_patches() ||
                           !(o.target_offsets->cwiseAbs().maxCoeff() <= kMaxLocal)))
    return bad("target_offsets needs one finite value per patch, within " +
               std::to_string(kMaxLocal) + " diagonals");
  if (o.frame) {
    const Frame& f = *o.frame;
    const Eigen::Matrix3d& R = f.rotation;
    const bool rotation = R.allFinite() && (R.transpose() * R - Eigen::Matrix3d::Identity()).norm() < 1e-6 &&
                          R.determinant() > 0;
    if (!rotation || !(f.scale > 0 && std::isfinite(f.scale)) || !f.translation.allFinite())
      return bad("frame needs a rotation (orthonormal, determinant 1), a positive finite scale "
                 "and a finite translation");
  }
  if (o.permutation) {
    std::array<int, 3> sorted = *o.permutation;
    std::sort(sorted.begin(), sorted.end());
    if (sorted != std::array<int, 3>{0, 1, 2}) return bad("permutation is not one of {0,1,2}");
  }
  return std::nullopt;
}

}  // namespace

Frame fit_frame(const LayoutGraph& graph, const Coloring& coloring, const RowMatrixX3d& V,
                const RowMatrixX3i& F) {
  const MeshSummary m = detail::summarize(graph, V, outward_faces(V, F));
  return similarity(V, graph.unreferenced, m.centroid, detail::fit_rotation(m.normals, m.area, coloring.patch_axis));
}

EmbeddingResult embed(const LayoutGraph& graph, const Coloring& coloring, const RowMatrixX3d& V,
                      const RowMatrixX3i& input, const EmbeddingOptions& options) {
  if (const int k = detail::unit_exponent(V, input)) {  // at unit scale, the frame scaled back
    EmbeddingOptions unit = options;
    if (options.frame) unit.frame = options.frame->scaled(k);
    EmbeddingResult result = embed(graph, coloring, detail::scaled(V, k), input, unit);
    result.embedding.frame = result.embedding.frame.scaled(-k);
    return result;
  }
  const RowMatrixX3i F = outward_faces(V, input);
  if (auto error = invalid_options(graph, coloring, options)) {
    EmbeddingResult result;
    result.report.add(*error);
    return result;
  }
  std::vector<std::array<int, 3>> perms;
  if (options.permutation) perms = {*options.permutation};
  else if (options.try_permutations) perms.assign(axis_permutations().begin(), axis_permutations().end());
  else perms = {{0, 1, 2}};

  const bool fitted = options.fit_rotation && !options.frame;
  const MeshSummary mesh = detail::summarize(graph, V, F);
  std::vector<Setup> setups;
  for (const auto& perm : perms) {
    Setup s;
    s.permutation = perm;
    s.coloring = permute(coloring, perm);
    ShapeSpaceResult ss = build_shape_space(graph, s.coloring);
    if (!ss.report.ok()) {
      EmbeddingResult result;
      result.report = ss.report;
      return result;
    }
    s.space = std::move(ss.space);
    if (options.frame) s.frame = *options.frame;
    else if (fitted) s.frame.rotation = detail::fit_rotation(mesh.normals, mesh.area, s.coloring.patch_axis);
    setups.push_back(std::move(s));
  }
  if (fitted && perms.size() > 1) {
    std::vector<Eigen::Matrix3d> rotations;
    for (const Setup& s : setups) rotations.push_back(s.frame.rotation);
    const auto [k, R] = detail::closest_to_identity(rotations);
    setups = {setups[k]};
    setups[0].frame.rotation = R;
  }
  // Scale and translation after the choice: one pass over V per distinct rotation.
  if (!options.frame)
    for (size_t k = 0; k < setups.size(); ++k)
      setups[k].frame = k > 0 && setups[k].frame.rotation == setups[k - 1].frame.rotation
                            ? setups[k - 1].frame
                            : similarity(V, graph.unreferenced, mesh.centroid, setups[k].frame.rotation);

  // Otherwise the paper's rule: the permutation of least energy.
  EmbeddingResult best;
  bool have = false;
  for (const Setup& s : setups) {
    // The RepairRules in turn, each only where the ones before fail; nesting_first only after
    // rounds (of the same pending_fixes) that met a face whose loops do not nest, as it would
    // repeat the others.
    std::array<bool, 2> unnested{false, false};  // by pending_fixes
    EmbeddingResult r = solve_setup(graph, s, V, F, options, {false, false}, unnested[0]);
    for (const RepairRules rules : {RepairRules{true, false}, RepairRules{false, true}, RepairRules{true, true}}) {
      if (r.report.ok() || (rules.nesting_first && !unnested[rules.pending_fixes])) continue;
      bool met = false;
      EmbeddingResult w = solve_setup(graph, s, V, F, options, rules, met);
      if (!rules.nesting_first) unnested[1] = met;
      if (w.report.ok()) r = std::move(w);
    }
    const bool better = !have || (r.report.ok() && !best.report.ok()) ||
                        (r.report.ok() == best.report.ok() &&
                         r.embedding.energy < best.embedding.energy);
    if (better) best = std::move(r);
    have = true;
  }
  return best;
}

}  // namespace polycube
