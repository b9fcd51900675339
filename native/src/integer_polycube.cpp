#include "polycube/integer_polycube.h"

#include "detail/difference_qp.h"

#include <algorithm>
#include <cmath>
#include <deque>
#include <set>
#include <sstream>

namespace polycube {

namespace {

using detail::DifferenceRow;

// ============================================================================================
// Integer difference constraints
// ============================================================================================

// x[to] >= x[from] + w; an equality row is two of them.
struct Edge {
  int from, to;
  long long w;
};

std::vector<Edge> edges_of(const std::vector<DifferenceRow>& rows) {
  std::vector<Edge> out;
  for (const DifferenceRow& r : rows) {
    const auto w = static_cast<long long>(std::llround(r.lower));
    out.push_back({r.j, r.i, w});
    if (r.equal) out.push_back({r.i, r.j, -w});
  }
  return out;
}

// The least x' >= x satisfying every edge: longest paths from x (Bellman-Ford with a FIFO
// queue). Terminates because the caller checked that there is no positive cycle.
std::vector<long long> raise(std::vector<long long> x, const std::vector<Edge>& edges) {
  const int n = int(x.size());
  std::vector<std::vector<int>> out(n);
  for (size_t e = 0; e < edges.size(); ++e) out[edges[e].from].push_back(int(e));
  std::deque<int> queue;
  std::vector<char> queued(n, 1);
  for (int i = 0; i < n; ++i) queue.push_back(i);
  while (!queue.empty()) {
    const int v = queue.front();
    queue.pop_front();
    queued[v] = 0;
    for (int e : out[v]) {
      const Edge& d = edges[e];
      if (x[d.to] >= x[v] + d.w) continue;
      x[d.to] = x[v] + d.w;
      if (!queued[d.to]) queued[d.to] = 1, queue.push_back(d.to);
    }
  }
  return x;
}

long long floor_half(long long a) { return a >= 0 ? a / 2 : -((1 - a) / 2); }

// A feasible integer point near t: the midpoint of the least feasible point above t and the
// greatest below it, floored. Both closures are feasible, so is their midpoint (the feasible
// set is convex), and flooring keeps every difference constraint with an integer bound
// (x_i - x_j >= c implies floor(x_i) - floor(x_j) >= c). t itself when it is feasible.
std::vector<long long> repair(const std::vector<long long>& t, const std::vector<DifferenceRow>& rows) {
  const std::vector<Edge> edges = edges_of(rows);
  std::vector<Edge> reversed;  // x[to] >= x[from] + w  <=>  -x[from] >= -x[to] + w
  for (const Edge& e : edges) reversed.push_back({e.to, e.from, e.w});
  std::vector<long long> minus_t(t.size());
  for (size_t i = 0; i < t.size(); ++i) minus_t[i] = -t[i];
  const std::vector<long long> up = raise(t, edges), down = raise(minus_t, reversed);
  std::vector<long long> x(t.size());
  for (size_t i = 0; i < t.size(); ++i) x[i] = floor_half(up[i] - down[i]);
  return x;
}

// ============================================================================================
// The embedding's constraints, in cells
// ============================================================================================

// Whole cells for a prescribed length: rounded, but never below one cell of its sign.
long long length_cells(double length, double h) {
  const long long c = std::max(1LL, std::llround(std::abs(length) / h));
  return length < 0 ? -c : c;
}

// A separation of `lower` local units still holds after scaling: the smallest whole number of
// cells at least that long, and at least one cell when it asks for any gap at all.
long long separation_cells(double lower, double h) {
  const auto c = static_cast<long long>(std::ceil(lower / h - 1e-9));
  return lower > 0 ? std::max(1LL, c) : c;
}

std::vector<DifferenceRow> base_rows(const Solution& s, const EmbeddingOptions& constraints, double h) {
  const ShapeSpace& space = s.embedding.space;
  std::vector<char> prescribed(s.graph.num_arcs(), 0);
  std::vector<DifferenceRow> rows;
  for (const ArcLength& l : constraints.lengths) {
    prescribed[l.arc] = 1;
    const Arc& arc = s.graph.arcs[l.arc];
    const int axis = space.arc_axis[l.arc];
    rows.push_back({space.node_patch(arc.v, axis), space.node_patch(arc.u, axis),
                    double(length_cells(l.length, h)), true, l.arc});
  }
  // The other arcs keep the sign the solution gave them (the mesh's), with a cell at least.
  for (int a = 0; a < s.graph.num_arcs(); ++a) {
    if (prescribed[a]) continue;
    const Arc& arc = s.graph.arcs[a];
    const int axis = space.arc_axis[a];
    const int pu = space.node_patch(arc.u, axis), pv = space.node_patch(arc.v, axis);
    if (s.polycube.arc_lengths[a] >= 0) rows.push_back({pv, pu, 1.0, false, a});
    else rows.push_back({pu, pv, 1.0, false, a});
  }
  for (const auto* list : {&constraints.separations, &s.embedding.separations_added})
    for (const Difference& d : *list) rows.push_back({d.i, d.j, double(separation_cells(d.lower, h)), false, -1});
  return rows;
}

Error infeasible(const std::vector<DifferenceRow>& rows, const std::vector<int>& cycle, double h) {
  Error e{ErrorCode::InfeasibleConstraints, {}, {}, {}, {}, {}, {}};
  std::set<int> patches, arcs;
  for (int r : cycle) {
    patches.insert(rows[r].i), patches.insert(rows[r].j);
    if (rows[r].tag >= 0) arcs.insert(rows[r].tag);
  }
  e.patches.assign(patches.begin(), patches.end());
  e.arcs.assign(arcs.begin(), arcs.end());
  std::ostringstream msg;
  msg << "with cells of size " << h << ", the rounded sign, length and separation constraints "
      << "contradict each other around a cycle of " << cycle.size() << " constraints";
  e.message = msg.str();
  return e;
}

// ============================================================================================
// Validity repair: keep the solution's order of the offsets that shape two touching faces
// ============================================================================================

void add_corner_patches(const LayoutGraph& graph, const ShapeSpace& space, int face, std::set<int>& out) {
  out.insert(face);
  for (const Loop& loop : graph.patches[face].loops)
    for (int n : loop.nodes)
      for (int a = 0; a < 3; ++a) out.insert(space.node_patch(n, a));
}

// One cell between every two same-axis patches of `group` in the order the solution has them;
// rows that would contradict the others are left out. Returns whether a row was added.
bool keep_order(const std::set<int>& group, const Solution& s, std::set<std::pair<int, int>>& used,
                std::vector<DifferenceRow>& rows) {
  const Eigen::VectorXd& o = s.embedding.offsets;
  const ShapeSpace& space = s.embedding.space;
  bool added = false;
  for (int a : group)
    for (int b : group) {
      if (space.patch_axis[a] != space.patch_axis[b] || !(o[a] > o[b]) || used.count({a, b})) continue;
      used.insert({a, b});
      rows.push_back({a, b, 1.0, false, -1});
      if (!detail::positive_cycle(space.num_patches(), rows).empty()) rows.pop_back();
      else added = true;
    }
  return added;
}

bool add_order_rows(const Solution& s, const Validity& v, std::set<std::pair<int, int>>& used,
                    std::vector<DifferenceRow>& rows) {
  const ShapeSpace& space = s.embedding.space;
  bool added = false;
  for (const auto& [p, q] : v.touching_faces) {
    std::set<int> group;
    add_corner_patches(s.graph, space, p, group);
    add_corner_patches(s.graph, space, q, group);
    added |= keep_order(group, s, used, rows);
  }
  for (int p : v.bad_faces) {
    std::set<int> group;
    add_corner_patches(s.graph, space, p, group);
    added |= keep_order(group, s, used, rows);
  }
  return added;
}

// ============================================================================================
// One cell size
// ============================================================================================

// Twice the area of a face; loops are counter-clockwise from outside, holes clockwise.
template <class Nodes>
double twice_face_area(const PolycubeFace& f, const Nodes& nodes) {
  const int u = (f.axis + 1) % 3, v = (f.axis + 2) % 3;
  double area = 0;
  for (const auto& loop : f.loops)
    for (size_t k = 0; k < loop.size(); ++k) {
      const int a = loop[k], b = loop[(k + 1) % loop.size()];
      area += double(nodes(a, u)) * double(nodes(b, v)) - double(nodes(b, u)) * double(nodes(a, v));
    }
  return area * f.sign;
}

void finish(const Solution& s, const std::vector<long long>& x, IntegerPolycube& cube) {
  const ShapeSpace& space = s.embedding.space;
  const int P = space.num_patches();
  cube.offsets.resize(P);
  for (int p = 0; p < P; ++p) cube.offsets[p] = int(x[p]);
  const Eigen::VectorXd scaled = cube.size * cube.offsets.cast<double>();
  cube.nodes.resize(s.graph.num_nodes(), 3);
  for (int n = 0; n < s.graph.num_nodes(); ++n)
    for (int a = 0; a < 3; ++a) cube.nodes(n, a) = cube.offsets[space.node_patch(n, a)];
  cube.arc_cells = space.arc_lengths(s.graph, cube.offsets.cast<double>()).array().round().cast<int>();
  cube.polycube = build_polycube(s.graph, space, scaled);
  cube.cells = 0;
  for (const PolycubeFace& f : cube.polycube.faces) cube.cells += std::llround(twice_face_area(f, cube.nodes)) / 2;
}

IntegerPolycubeResult at_size(const Solution& s, const EmbeddingOptions& constraints, double h,
                              int max_rounds) {
  IntegerPolycubeResult result;
  IntegerPolycube& cube = result.cube;
  cube.size = h;
  cube.fractional = s.embedding.offsets / h;
  const int P = s.embedding.space.num_patches();
  std::vector<long long> t(P);
  for (int p = 0; p < P; ++p) t[p] = std::llround(cube.fractional[p]);

  std::vector<DifferenceRow> rows = base_rows(s, constraints, h);
  std::set<std::pair<int, int>> used;
  ValidityOptions vo;
  vo.min_length = 0.5 * h;
  std::vector<long long> x;
  for (cube.rounds = 1;; ++cube.rounds) {
    const std::vector<int> cycle = detail::positive_cycle(P, rows);
    if (!cycle.empty()) {
      result.report.add(infeasible(rows, cycle, h));
      return result;
    }
    x = repair(t, rows);
    Eigen::VectorXd scaled(P);
    for (int p = 0; p < P; ++p) scaled[p] = h * double(x[p]);
    cube.validity = check_validity(s.graph, s.embedding.space, scaled, vo);
    if (cube.validity.valid || cube.rounds >= max_rounds) break;
    if (!add_order_rows(s, cube.validity, used, rows)) break;
  }
  cube.moved = 0;
  for (int p = 0; p < P; ++p) cube.moved += x[p] != t[p];
  finish(s, x, cube);
  if (!cube.validity.valid) result.report.merge(cube.validity.report);
  return result;
}

// Surface area of the solution's polycube, local units.
double surface_area(const Solution& s) {
  double area = 0;
  for (const PolycubeFace& f : s.polycube.faces) area += 0.5 * twice_face_area(f, s.polycube.nodes);
  return area;
}

Report check_input(const Solution& s, const IntegerPolycubeOptions& o) {
  Report r = check_solved(s);
  if (!r.ok()) return r;
  const EmbeddingOptions& c = s.input->options.embedding;
  auto bad = [&](const std::string& what) { r.add({ErrorCode::InvalidArgument, what, {}, {}, {}, {}, {}}); };
  if (!(o.size > 0 && o.size <= 1)) bad("size must be in (0, 1] (a fraction of the diagonal)");
  if (o.cells < 0) bad("cells must be >= 0");
  const double estimate = o.cells > 0 ? o.cells : surface_area(s) / (o.size * o.size);
  if (r.ok() && estimate > double(o.max_cells)) {
    std::ostringstream msg;
    msg << "about " << std::llround(estimate) << " cells on the surface (";
    if (o.cells > 0) msg << "as asked";
    else msg << "cell size " << o.size;
    msg << ") is more than max_cells " << o.max_cells << ": ask for fewer or larger cells";
    bad(msg.str());
  }
  for (const ArcLength& l : c.lengths)
    if (l.arc < 0 || l.arc >= s.graph.num_arcs()) bad("prescribed length names no arc: " + std::to_string(l.arc));
  for (const Difference& d : c.separations)
    if (d.i < 0 || d.j < 0 || d.i >= s.graph.num_patches() || d.j >= s.graph.num_patches())
      bad("separation names no patch: " + std::to_string(d.i) + ", " + std::to_string(d.j));
  return r;
}

}  // namespace

// ============================================================================================
// Entry
// ============================================================================================

IntegerPolycubeResult integer_polycube(const Solution& solution, const IntegerPolycubeOptions& options) {
  IntegerPolycubeResult result;
  result.report = check_input(solution, options);
  if (!result.report.ok()) return result;
  const EmbeddingOptions& constraints = solution.input->options.embedding;
  if (options.cells == 0) return at_size(solution, constraints, options.size, options.max_rounds);

  // Cells ~ area / h^2; rounding and the one-cell minimum shift the count, so correct h a few
  // times by the same law and keep the closest valid result.
  double h = std::sqrt(surface_area(solution) / options.cells);
  for (int attempt = 0; attempt < 4; ++attempt) {
    IntegerPolycubeResult r = at_size(solution, constraints, h, options.max_rounds);
    const auto miss = [&](const IntegerPolycubeResult& x) { return std::abs(double(x.cube.cells - options.cells)); };
    if (attempt == 0 || (r.report.ok() && (!result.report.ok() || miss(r) < miss(result)))) result = r;
    if (!r.report.ok() || r.cube.cells == 0) break;
    h *= std::sqrt(double(r.cube.cells) / options.cells);
  }
  return result;
}

}  // namespace polycube
