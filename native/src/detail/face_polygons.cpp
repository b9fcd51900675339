#include "detail/face_polygons.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <utility>

namespace polycube::detail {

namespace {

// (b - a) x (c - b): positive where a -> b -> c turns left.
double turn(const Eigen::Vector2d& a, const Eigen::Vector2d& b, const Eigen::Vector2d& c) {
  const Eigen::Vector2d u = b - a, v = c - b;
  return u.x() * v.y() - u.y() * v.x();
}

// Closed test against a counter-clockwise triangle.
bool in_triangle(const Eigen::Vector2d& a, const Eigen::Vector2d& b, const Eigen::Vector2d& c,
                 const Eigen::Vector2d& p) {
  return turn(a, b, p) >= 0 && turn(b, c, p) >= 0 && turn(c, a, p) >= 0;
}

// ============================================================================================
// Ear clipping on a doubly linked ring (after the hole bridging of Eberly / earcut)
// ============================================================================================

struct RingNode {
  int id;  // vertex number in the concatenated input
  Eigen::Vector2d p;
  int prev, next;
  bool removed = false;
};

class EarClipper {
 public:
  explicit EarClipper(const std::vector<Ring>& loops) {
    int id = 0;
    int outer = -1;
    std::vector<int> holes;
    for (size_t l = 0; l < loops.size(); ++l) {
      const int start = link(loops[l], id, /*ccw=*/l == 0);
      id += int(loops[l].size());
      if (start < 0) continue;
      if (l == 0) outer = start;
      else holes.push_back(leftmost(start));
    }
    start_ = outer;
    if (outer < 0) return;
    std::sort(holes.begin(), holes.end(), [&](int a, int b) {
      return std::make_pair(nodes_[a].p.x(), nodes_[a].p.y()) <
             std::make_pair(nodes_[b].p.x(), nodes_[b].p.y());
    });
    for (int h : holes) {
      const int bridge = find_bridge(h, start_);
      if (bridge >= 0) split(bridge, h);
    }
  }

  std::vector<std::array<int, 3>> run() {
    std::vector<std::array<int, 3>> triangles;
    if (start_ < 0) return triangles;
    build_reflex_grid();
    int ear = start_, stop = ear;
    while (nodes_[ear].prev != nodes_[ear].next) {
      const int prev = nodes_[ear].prev, next = nodes_[ear].next;
      if (is_ear(ear)) {
        triangles.push_back({nodes_[prev].id, nodes_[ear].id, nodes_[next].id});
        remove(ear);
        ear = stop = nodes_[next].next;
        continue;
      }
      ear = next;
      if (ear != stop) continue;
      // A full turn without an ear: only degenerate (zero-area) corners or a ring that is not
      // simple (an invalid embedding) get here. Drop flat corners, else force one ear.
      if (!drop_flat_corners(ear)) {
        const int forced = first_convex(ear);
        triangles.push_back({nodes_[nodes_[forced].prev].id, nodes_[forced].id,
                             nodes_[nodes_[forced].next].id});
        ear = nodes_[forced].next;
        remove(forced);
      }
      stop = ear;
    }
    return triangles;
  }

 private:
  std::vector<RingNode> nodes_;
  int start_ = -1;
  // Uniform grid of the vertices that were reflex after bridging; clipping only makes corners
  // more convex, so nothing else can block an ear.
  Eigen::Vector2d lo_, cell_;
  int nx_ = 1, ny_ = 1;
  std::vector<std::vector<int>> grid_;

  const Eigen::Vector2d& pt(int n) const { return nodes_[n].p; }

  int add(int id, const Eigen::Vector2d& p, int last) {
    const int n = int(nodes_.size());
    nodes_.push_back({id, p, n, n});
    if (last >= 0) {
      nodes_[n].prev = last;
      nodes_[n].next = nodes_[last].next;
      nodes_[nodes_[last].next].prev = n;
      nodes_[last].next = n;
    }
    return n;
  }

  int link(const Ring& ring, int first_id, bool ccw) {
    if (ring.size() < 3) return -1;
    const bool forward = (signed_area(ring) > 0) == ccw;
    int last = -1;
    for (size_t k = 0; k < ring.size(); ++k) {
      const size_t i = forward ? k : ring.size() - 1 - k;
      last = add(first_id + int(i), ring[i], last);
    }
    return last;
  }

  int leftmost(int start) const {
    int best = start;
    for (int p = nodes_[start].next; p != start; p = nodes_[p].next)
      if (pt(p).x() < pt(best).x() || (pt(p).x() == pt(best).x() && pt(p).y() < pt(best).y()))
        best = p;
    return best;
  }

  bool convex(int n) const { return turn(pt(nodes_[n].prev), pt(n), pt(nodes_[n].next)) > 0; }

  // Whether the diagonal a-b leaves a into the polygon's interior.
  bool locally_inside(int a, int b) const {
    const int ap = nodes_[a].prev, an = nodes_[a].next;
    return convex(a) ? turn(pt(a), pt(b), pt(an)) <= 0 && turn(pt(a), pt(ap), pt(b)) <= 0
                     : turn(pt(a), pt(b), pt(ap)) > 0 || turn(pt(a), pt(an), pt(b)) > 0;
  }

  bool sector_contains_sector(int m, int p) const {
    return turn(pt(nodes_[m].prev), pt(m), pt(nodes_[p].prev)) > 0 &&
           turn(pt(nodes_[p].next), pt(m), pt(nodes_[m].next)) > 0;
  }

  // A vertex of the outer ring visible from the hole's leftmost vertex h: the nearest edge hit
  // by a ray to the left, then the reflex vertex in the swept triangle closest in angle.
  int find_bridge(int h, int outer) const {
    const double hx = pt(h).x(), hy = pt(h).y();
    double qx = -std::numeric_limits<double>::infinity();
    int m = -1;
    int p = outer;
    do {
      const Eigen::Vector2d &a = pt(p), &b = pt(nodes_[p].next);
      if (hy <= a.y() && hy >= b.y() && b.y() != a.y()) {
        const double x = a.x() + (hy - a.y()) * (b.x() - a.x()) / (b.y() - a.y());
        if (x <= hx && x > qx) {
          qx = x;
          m = a.x() < b.x() ? p : nodes_[p].next;
          if (x == hx) return m;
        }
      }
      p = nodes_[p].next;
    } while (p != outer);
    if (m < 0) return -1;
    const int stop = m;
    const Eigen::Vector2d mp = pt(m);
    double tan_min = std::numeric_limits<double>::infinity();
    p = m;
    do {
      const Eigen::Vector2d& q = pt(p);
      const Eigen::Vector2d t0(hy < mp.y() ? hx : qx, hy), t2(hy < mp.y() ? qx : hx, hy);
      if (hx >= q.x() && q.x() >= mp.x() && hx != q.x() && in_triangle(t0, mp, t2, q)) {
        const double tan = std::abs(hy - q.y()) / (hx - q.x());
        if (locally_inside(p, h) &&
            (tan < tan_min || (tan == tan_min && (q.x() > pt(m).x() ||
                                                  (q.x() == pt(m).x() &&
                                                   sector_contains_sector(m, p)))))) {
          m = p;
          tan_min = tan;
        }
      }
      p = nodes_[p].next;
    } while (p != stop);
    return m;
  }

  // Joins the hole at h to the outer ring at a by the doubled edge a-h.
  void split(int a, int h) {
    const int a2 = add(nodes_[a].id, pt(a), -1), h2 = add(nodes_[h].id, pt(h), -1);
    const int an = nodes_[a].next, hp = nodes_[h].prev;
    nodes_[a].next = h;
    nodes_[h].prev = a;
    nodes_[a2].next = an;
    nodes_[an].prev = a2;
    nodes_[h2].next = a2;
    nodes_[a2].prev = h2;
    nodes_[hp].next = h2;
    nodes_[h2].prev = hp;
  }

  void remove(int n) {
    nodes_[nodes_[n].prev].next = nodes_[n].next;
    nodes_[nodes_[n].next].prev = nodes_[n].prev;
    nodes_[n].removed = true;
  }

  std::pair<int, int> cell(const Eigen::Vector2d& p) const {
    const int i = std::clamp(int((p.x() - lo_.x()) / cell_.x()), 0, nx_ - 1);
    const int j = std::clamp(int((p.y() - lo_.y()) / cell_.y()), 0, ny_ - 1);
    return {i, j};
  }

  void build_reflex_grid() {
    Eigen::Vector2d lo = pt(start_), hi = lo;
    int count = 0;
    int p = start_;
    do {
      lo = lo.cwiseMin(pt(p));
      hi = hi.cwiseMax(pt(p));
      ++count;
      p = nodes_[p].next;
    } while (p != start_);
    nx_ = ny_ = std::max(1, int(std::sqrt(double(count)) / 2));
    lo_ = lo;
    cell_ = ((hi - lo) / double(nx_)).cwiseMax(Eigen::Vector2d::Constant(1e-300));
    grid_.assign(size_t(nx_) * ny_, {});
    do {
      if (!convex(p)) {
        const auto [i, j] = cell(pt(p));
        grid_[size_t(j) * nx_ + i].push_back(p);
      }
      p = nodes_[p].next;
    } while (p != start_);
  }

  bool is_ear(int b) const {
    const int a = nodes_[b].prev, c = nodes_[b].next;
    if (!convex(b)) return false;
    const Eigen::Vector2d lo = pt(a).cwiseMin(pt(b)).cwiseMin(pt(c));
    const Eigen::Vector2d hi = pt(a).cwiseMax(pt(b)).cwiseMax(pt(c));
    const auto [i0, j0] = cell(lo);
    const auto [i1, j1] = cell(hi);
    for (int j = j0; j <= j1; ++j)
      for (int i = i0; i <= i1; ++i)
        for (int p : grid_[size_t(j) * nx_ + i]) {
          if (nodes_[p].removed || p == a || p == b || p == c) continue;
          const Eigen::Vector2d& q = pt(p);
          // Copies of the corners made by bridging sit on the triangle but do not block it.
          if (q == pt(a) || q == pt(b) || q == pt(c)) continue;
          if (in_triangle(pt(a), pt(b), pt(c), q) && !convex(p)) return false;
        }
    return true;
  }

  // Removes the zero-area corners of the ring through `ear` (one turn); `ear` stays live.
  bool drop_flat_corners(int& ear) {
    int count = 1;
    for (int p = nodes_[ear].next; p != ear; p = nodes_[p].next) ++count;
    bool dropped = false;
    for (int s = 0; s < count && nodes_[ear].prev != nodes_[ear].next; ++s) {
      const int next = nodes_[ear].next;
      if (turn(pt(nodes_[ear].prev), pt(ear), pt(next)) == 0) {
        remove(ear);
        dropped = true;
      }
      ear = next;
    }
    return dropped;
  }

  int first_convex(int start) const {
    int p = start;
    do {
      if (convex(p)) return p;
      p = nodes_[p].next;
    } while (p != start);
    return start;
  }
};

}  // namespace

double signed_area(const Ring& ring) {
  double a = 0.0;
  for (size_t i = 0, j = ring.size() - 1; i < ring.size(); j = i++)
    a += ring[j].x() * ring[i].y() - ring[i].x() * ring[j].y();
  return 0.5 * a;
}

bool inside_or_on(const Ring& ring, const Eigen::Vector2d& p) {
  bool inside = false;
  for (size_t i = 0, j = ring.size() - 1; i < ring.size(); j = i++) {
    const Eigen::Vector2d &a = ring[j], &b = ring[i];
    const Eigen::Vector2d lo = a.cwiseMin(b), hi = a.cwiseMax(b);
    if (turn(a, b, p) == 0 && (p.array() >= lo.array()).all() && (p.array() <= hi.array()).all())
      return true;
    if ((a.y() > p.y()) != (b.y() > p.y()) &&
        p.x() < a.x() + (p.y() - a.y()) * (b.x() - a.x()) / (b.y() - a.y()))
      inside = !inside;
  }
  return inside;
}

std::vector<std::array<int, 3>> triangulate(const std::vector<Ring>& loops) {
  return EarClipper(loops).run();
}

std::vector<std::vector<int>> convex_pieces(const Ring& points,
                                            const std::vector<std::array<int, 3>>& triangles) {
  const int t = int(triangles.size());
  std::vector<std::vector<int>> pieces(t);
  std::vector<int> owner(t);  // union-find over triangles: the piece holding each
  std::map<std::pair<int, int>, int> directed;  // edge u->v -> triangle
  for (int k = 0; k < t; ++k) {
    pieces[k] = {triangles[k][0], triangles[k][1], triangles[k][2]};
    owner[k] = k;
    for (int e = 0; e < 3; ++e) directed[{triangles[k][e], triangles[k][(e + 1) % 3]}] = k;
  }
  auto find = [&](int k) {
    while (owner[k] != k) k = owner[k] = owner[owner[k]];
    return k;
  };
  auto position = [](const std::vector<int>& poly, int u, int v) {
    for (size_t i = 0; i < poly.size(); ++i)
      if (poly[i] == u && poly[(i + 1) % poly.size()] == v) return int(i);
    return -1;
  };
  for (const auto& [edge, k] : directed) {
    const auto twin = directed.find({edge.second, edge.first});
    if (twin == directed.end() || edge.first > edge.second) continue;  // boundary, or seen
    const int a = find(k), b = find(twin->second);
    if (a == b) continue;
    const int u = edge.first, v = edge.second;
    const int ia = position(pieces[a], u, v), ib = position(pieces[b], v, u);
    if (ia < 0 || ib < 0) continue;
    // A = [u, v, a1..ak], B = [v, u, b1..bm]  ->  [v, a1..ak, u, b1..bm].
    std::vector<int> merged;
    const int na = int(pieces[a].size()), nb = int(pieces[b].size());
    for (int s = 1; s <= na - 1; ++s) merged.push_back(pieces[a][(ia + s) % na]);
    for (int s = 1; s <= nb - 1; ++s) merged.push_back(pieces[b][(ib + s) % nb]);
    // merged = [v, a1..ak, u, b1..bm]; check the two corners that changed, at u and v.
    const int nm = int(merged.size());
    const int iu = na - 1;
    auto corner_ok = [&](int i) {
      return turn(points[merged[(i + nm - 1) % nm]], points[merged[i]],
                  points[merged[(i + 1) % nm]]) >= 0;
    };
    if (!corner_ok(0) || !corner_ok(iu)) continue;
    pieces[a] = std::move(merged);
    pieces[b].clear();
    owner[b] = a;
  }
  std::vector<std::vector<int>> result;
  for (int k = 0; k < t; ++k)
    if (find(k) == k) result.push_back(std::move(pieces[k]));
  return result;
}

}  // namespace polycube::detail
