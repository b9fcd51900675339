#include "validity.h"

#include "detail/box_sweep.h"
#include "detail/require.h"
#include "face_geometry.h"

#include <algorithm>
#include <cmath>
#include <memory>
#include <sstream>

namespace polycube::detail {

namespace {

using Box2 = Eigen::AlignedBox2d;
using Box3 = Eigen::AlignedBox3d;
using Interval = std::pair<double, double>;  // closed

Box2 segment_box(const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
  return Box2(a.cwiseMin(b), a.cwiseMax(b));
}

// Sorted and merged in place.
void merge_closed(std::vector<Interval>& intervals) {
  std::sort(intervals.begin(), intervals.end());
  size_t merged = 0;
  for (const Interval& i : intervals) {
    if (merged > 0 && i.first <= intervals[merged - 1].second)
      intervals[merged - 1].second = std::max(intervals[merged - 1].second, i.second);
    else
      intervals[merged++] = i;
  }
  intervals.resize(merged);
}

// Appends the crossings (sorted here) two by two to `intervals`.
void append_pairs(std::vector<double>& crossings, std::vector<Interval>& intervals) {
  std::sort(crossings.begin(), crossings.end());
  for (size_t k = 0; k + 1 < crossings.size(); k += 2)
    intervals.emplace_back(crossings[k], crossings[k + 1]);
}

// The edges of a face that run along in-plane axis `wi` (constant other coordinate), bucketed
// by their extent in wi so that a section of a face with many holes touches few of them. The
// bins are ranges of one array (a face's edges are few, and faces are many).
struct EdgeBins {
  struct Edge {
    double lo, hi, at;  // extent along wi, coordinate along the other axis
  };
  double start = 0.0, width = 1.0;
  std::vector<int> first;   // #bins + 1: bin b is edges[first[b], first[b + 1])
  std::vector<Edge> edges;

  EdgeBins(const FaceGeometry& f, int wi) {
    std::vector<Edge> all;
    for (const Ring& ring : f.rings)
      for (size_t i = 0, j = ring.size() - 1; i < ring.size(); j = i++) {
        const double lo = std::min(ring[i][wi], ring[j][wi]);
        const double hi = std::max(ring[i][wi], ring[j][wi]);
        if (lo < hi) all.push_back({lo, hi, ring[i][1 - wi]});
      }
    first.assign(std::max<size_t>(1, all.size()) + 1, 0);
    if (all.empty()) return;
    double end = all[0].hi;
    start = all[0].lo;
    for (const Edge& e : all) start = std::min(start, e.lo), end = std::max(end, e.hi);
    width = std::max((end - start) / double(bins()), 1e-300);
    for (const Edge& e : all)
      for (size_t b = bin(e.lo); b <= bin(e.hi); ++b) ++first[b + 1];
    for (size_t b = 0; b < bins(); ++b) first[b + 1] += first[b];
    edges.resize(first.back());
    std::vector<int> fill(first.begin(), first.end() - 1);
    for (const Edge& e : all)
      for (size_t b = bin(e.lo); b <= bin(e.hi); ++b) edges[fill[b]++] = e;
  }
  size_t bins() const { return first.size() - 1; }
  size_t bin(double w) const {
    const double k = std::floor((w - start) / width);
    return size_t(std::clamp(k, 0.0, double(bins() - 1)));
  }
};

// Per face and in-plane axis, built on first use.
class SectionIndex {
 public:
  explicit SectionIndex(const std::vector<FaceGeometry>& faces)
      : faces_(faces), bins_(faces.size()) {}
  // The closed face p cut by the line {x_b = w0} in its plane, as intervals along the line.
  // The open sections just above and just below the line (half-open crossing rules) have the
  // closed section as the union of their closures, so lines through vertices and along edges
  // need no special case.
  std::vector<Interval> operator()(int p, int b, double w0) {
    const int wi = b == faces_[p].u ? 0 : 1;
    auto& slot = bins_[p][wi];
    if (!slot) slot = std::make_unique<EdgeBins>(faces_[p], wi);
    const size_t k = slot->bin(w0);
    above_.clear();
    below_.clear();
    for (int e = slot->first[k]; e < slot->first[k + 1]; ++e) {
      const EdgeBins::Edge& edge = slot->edges[e];
      if (edge.lo <= w0 && w0 < edge.hi) above_.push_back(edge.at);
      if (edge.lo < w0 && w0 <= edge.hi) below_.push_back(edge.at);
    }
    std::vector<Interval> all;
    append_pairs(above_, all);
    append_pairs(below_, all);
    merge_closed(all);
    return all;
  }

 private:
  const std::vector<FaceGeometry>& faces_;
  std::vector<std::array<std::unique_ptr<EdgeBins>, 2>> bins_;
  std::vector<double> above_, below_;  // scratch
};

std::vector<Interval> intersect(const std::vector<Interval>& a, const std::vector<Interval>& b) {
  std::vector<Interval> out;
  for (size_t i = 0, j = 0; i < a.size() && j < b.size();) {
    const double lo = std::max(a[i].first, b[j].first);
    const double hi = std::min(a[i].second, b[j].second);
    if (lo <= hi) out.emplace_back(lo, hi);
    (a[i].second < b[j].second) ? ++i : ++j;
  }
  return out;
}

bool covered(const Interval& x, const std::vector<Interval>& by) {
  for (const Interval& c : by)
    if (c.first <= x.first && x.second <= c.second) return true;
  return false;
}

// Perpendicular faces meet only on the line where their planes cross; compare their sections
// there. The arcs they share lie on that line and are allowed.
// arcs  #P the arcs of each face (FaceGeometry::arcs, all loops)
bool perpendicular_touch(const LayoutGraph& graph, const RowMatrixX3d& nodes,
                         const FaceGeometry& p, const FaceGeometry& q, double op, double oq,
                         const std::vector<size_t>& arcs, SectionIndex& sections) {
  const int line = 3 - p.axis - q.axis;
  const std::vector<Interval> both =
      intersect(sections(p.patch, q.axis, oq), sections(q.patch, p.axis, op));
  if (both.empty()) return false;
  // Shared arcs are on both faces: scan the one with fewer (a plate with many holes is big).
  const bool p_smaller = arcs[p.patch] <= arcs[q.patch];
  const FaceGeometry& scan = p_smaller ? p : q;
  const int other = p_smaller ? q.patch : p.patch;
  std::vector<Interval> shared;
  for (const auto& loop : scan.arcs)
    for (int a : loop) {
      const Arc& arc = graph.arcs[a];
      if (arc.left != other && arc.right != other) continue;
      const double x0 = nodes(arc.u, line), x1 = nodes(arc.v, line);
      shared.emplace_back(std::min(x0, x1), std::max(x0, x1));
    }
  merge_closed(shared);
  for (const Interval& x : both)
    if (!covered(x, shared)) return true;
  return false;
}

// Even-odd over all loops of the face; boundary points count as inside.
bool inside_face(const FaceGeometry& f, const Eigen::Vector2d& x) {
  bool inside = false;
  for (const Ring& ring : f.rings)
    if (inside_or_on(ring, x)) inside = !inside;
  return inside;
}

// Coplanar faces touch iff an edge of one meets an edge of the other or one lies in the other.
bool parallel_touch(const FaceGeometry& p, const FaceGeometry& q) {
  std::vector<Box2> boxes;
  std::vector<char> of_q;
  for (const FaceGeometry* f : {&p, &q})
    for (const Ring& ring : f->rings)
      for (size_t i = 0, j = ring.size() - 1; i < ring.size(); j = i++) {
        boxes.push_back(segment_box(ring[j], ring[i]));
        of_q.push_back(f == &q);
      }
  // Axis-parallel segments intersect exactly when their boxes do.
  for (const auto& [i, j] : overlapping_pairs<2>(boxes))
    if (of_q[i] != of_q[j]) return true;
  return inside_face(p, q.rings[0][0]) || inside_face(q, p.rings[0][0]);
}

// Arcs of one face that meet anywhere but at their common node.
std::vector<ArcContact> arc_contacts(const FaceGeometry& f) {
  std::vector<Box2> boxes;
  std::vector<std::pair<int, int>> where;  // (loop, index)
  for (size_t k = 0; k < f.rings.size(); ++k)
    for (size_t i = 0; i < f.rings[k].size(); ++i) {
      const size_t j = (i + 1) % f.rings[k].size();
      boxes.push_back(segment_box(f.rings[k][i], f.rings[k][j]));
      where.emplace_back(int(k), int(i));
    }
  std::vector<ArcContact> contacts;
  for (const auto& [s, t] : overlapping_pairs<2>(boxes)) {
    const auto [ks, is] = where[s];
    const auto [kt, it] = where[t];
    const int n = int(f.rings[ks].size());
    if (ks == kt && ((is + 1) % n == it || (it + 1) % n == is)) continue;  // consecutive
    contacts.push_back({f.patch, f.arcs[ks][is], f.arcs[kt][it]});
  }
  return contacts;
}

// With no arcs meeting, the loops are disjoint simple curves: valid iff the holes run against
// the outer loop, lie inside it and not inside each other.
bool loops_nest(const FaceGeometry& f) {
  if (f.areas[0] == 0.0) return false;
  std::vector<Eigen::AlignedBox2d> boxes;
  for (size_t k = 1; k < f.rings.size(); ++k) {
    if (f.areas[k] * f.areas[0] >= 0.0) return false;
    if (!inside_or_on(f.rings[0], f.rings[k][0])) return false;
    Box2 box(f.rings[k][0]);
    for (const auto& x : f.rings[k]) box.extend(x);
    boxes.push_back(box);
  }
  for (const auto& [i, j] : overlapping_pairs<2>(boxes))
    if (inside_or_on(f.rings[i + 1], f.rings[j + 1][0]) ||
        inside_or_on(f.rings[j + 1], f.rings[i + 1][0]))
      return false;
  return true;
}

Box3 face_box(const RowMatrixX3d& nodes, const FaceGeometry& f) {
  Box3 box;
  for (const auto& loop : f.loops)
    for (int n : loop) box.extend(nodes.row(n).transpose());
  return box;
}

std::vector<int> mesh_faces(const LayoutGraph& graph, std::initializer_list<int> patches) {
  std::vector<int> faces;
  for (int p : patches)
    faces.insert(faces.end(), graph.patches[p].faces.begin(), graph.patches[p].faces.end());
  return faces;
}

void report_zero_arc(const LayoutGraph& graph, int a, double length, double minimum,
                     Report& report) {
  const Arc& arc = graph.arcs[a];
  std::ostringstream msg;
  msg << "arc " << a << " has length " << length << ", below its minimum " << minimum;
  Error e{ErrorCode::ZeroLengthArc, msg.str(), {}, {}, {}, {arc.left, arc.right}, {a}};
  for (size_t i = 0; i + 1 < arc.vertices.size(); ++i)
    e.edges.emplace_back(arc.vertices[i], arc.vertices[i + 1]);
  report.add(std::move(e));
}

// Arc a's minimum |L| and coplanar faces p, q's smallest distance (ValidityOptions).
double arc_minimum(const ValidityOptions& o, int a) {
  return o.arc_min_lengths.empty() ? o.min_length : std::min(o.min_length, o.arc_min_lengths[a]);
}

double face_gap(const ValidityOptions& o, int p, int q) {
  return o.patch_gaps.empty() ? o.min_length
                              : std::min({o.min_length, o.patch_gaps[p], o.patch_gaps[q]});
}

}  // namespace

ValidityDetail check_validity_detail(const LayoutGraph& graph, const ShapeSpace& space,
                                     const Eigen::VectorXd& offsets,
                                     const ValidityOptions& options) {
  ValidityDetail out;
  Validity& v = out.validity;
  const RowMatrixX3d nodes = space.evaluate_offsets(offsets);
  const Eigen::VectorXd lengths = space.arc_lengths(graph, offsets);
  POLYCUBE_REQUIRE(options.arc_min_lengths.empty() || int(options.arc_min_lengths.size()) == graph.num_arcs(),
                   "arc_min_lengths needs one value per arc");
  POLYCUBE_REQUIRE(options.patch_gaps.empty() || int(options.patch_gaps.size()) == graph.num_patches(),
                   "patch_gaps needs one value per patch");
  // The embedding puts active constraints exactly at their minimum; round-off must not make
  // them count as too short (nor coplanar faces at that distance as touching).
  const double tight = 1 - 1e-9;
  for (int a = 0; a < graph.num_arcs(); ++a)
    if (std::abs(lengths[a]) < tight * arc_minimum(options, a)) {
      v.zero_arcs.push_back(a);
      report_zero_arc(graph, a, lengths[a], arc_minimum(options, a), v.report);
    }

  std::vector<FaceGeometry> faces;
  for (int p = 0; p < graph.num_patches(); ++p) {
    faces.push_back(face_geometry(graph, space, nodes, p));
    const std::vector<ArcContact> contacts = arc_contacts(faces.back());
    if (contacts.empty() && loops_nest(faces.back())) continue;
    v.bad_faces.push_back(p);
    if (contacts.empty()) out.unnested_faces.push_back(p);
    std::ostringstream msg;
    msg << "face of patch " << p
        << (contacts.empty() ? ": a hole lies outside its outer loop or inside another hole"
                             : ": two of its arcs cross or touch");
    Error e{ErrorCode::SelfIntersection, msg.str(), {}, {}, mesh_faces(graph, {p}), {p}, {}};
    for (const ArcContact& c : contacts) {
      e.arcs.push_back(c.a);
      e.arcs.push_back(c.b);
    }
    v.report.add(std::move(e));
    out.arc_contacts.insert(out.arc_contacts.end(), contacts.begin(), contacts.end());
  }

  // Broad phase on face boxes grown by half the separation, so near-coplanar faces pair up.
  std::vector<Box3> boxes;
  for (const FaceGeometry& f : faces) {
    Box3 box = face_box(nodes, f);
    box.min().array() -= 0.5 * options.min_length;
    box.max().array() += 0.5 * options.min_length;
    boxes.push_back(box);
  }
  SectionIndex sections(faces);
  std::vector<size_t> arcs(faces.size(), 0);
  for (const FaceGeometry& f : faces)
    for (const auto& loop : f.arcs) arcs[f.patch] += loop.size();
  for (const auto& [p, q] : overlapping_pairs<3>(boxes)) {
    const FaceGeometry &fp = faces[p], &fq = faces[q];
    const bool touch =
        fp.axis == fq.axis
            ? std::abs(offsets[p] - offsets[q]) < tight * face_gap(options, p, q) &&
                  parallel_touch(fp, fq)
            : perpendicular_touch(graph, nodes, fp, fq, offsets[p], offsets[q], arcs, sections);
    if (!touch) continue;
    v.touching_faces.emplace_back(p, q);
    std::ostringstream msg;
    msg << "faces of patches " << p << " and " << q << " touch or cross";
    v.report.add({ErrorCode::SelfIntersection, msg.str(), {}, {}, mesh_faces(graph, {p, q}),
                  {p, q}, {}});
  }
  v.valid = v.zero_arcs.empty() && v.bad_faces.empty() && v.touching_faces.empty();
  return out;
}

}  // namespace polycube::detail

namespace polycube {

Validity check_validity(const LayoutGraph& graph, const ShapeSpace& space,
                        const Eigen::VectorXd& offsets, const ValidityOptions& options) {
  return detail::check_validity_detail(graph, space, offsets, options).validity;
}

}  // namespace polycube
