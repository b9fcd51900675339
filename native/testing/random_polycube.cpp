// Seeded random polycubes with known truth. The surface is a set of axis-aligned rectangles
// whose shared boundaries carry bit-identical samples, welded into a conforming triangle mesh;
// the truth (nodes, arcs, patches, genus, inner loops) is measured on that mesh, which also
// rejects non-manifold or degenerate layouts.
#include "polycube/random_polycube.h"

#include "detail/require.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>
#include <limits>
#include <numeric>
#include <random>
#include <stdexcept>
#include <string>
#include <unordered_map>
#include <vector>

namespace polycube {
namespace {

using Rng = std::mt19937_64;
using Point = std::array<double, 3>;
using Triangle = std::array<int, 3>;

constexpr double kPi = 3.14159265358979323846;
constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kMinArcFraction = 0.05;  // shortest polycube edge / bounding-box diagonal
constexpr int kMaxAttempts = 100000;
constexpr int kSmoothIterations = 3;

// ---- Portable random numbers ------------------------------------------------------------
// std:: distributions differ across standard libraries; these are the same everywhere.

double uniform01(Rng& rng) { return static_cast<double>(rng() >> 11) * 0x1.0p-53; }

double uniform(Rng& rng, double lo, double hi) { return lo + (hi - lo) * uniform01(rng); }

int uniform_int(Rng& rng, int lo, int hi) {  // inclusive bounds
  return lo + static_cast<int>(rng() % static_cast<std::uint64_t>(hi - lo + 1));
}

// ---- Rectangles and their triangulation ---------------------------------------------------

// A rectangle of the surface on the plane p[axis] = c, sampled at u along axis+1 and v along
// axis+2 (cyclically). Rectangles that meet share their boundary samples bit for bit, so
// welding vertices by exact position gives a conforming mesh.
struct Rect {
  int axis;
  bool positive;  // outward normal is +e_axis
  double c;
  std::vector<double> u, v;
};

struct Mesh {
  std::vector<Point> V;
  std::vector<Triangle> F;
  std::vector<int> normal;  // per triangle: 2 * axis + (outward normal positive)
};

// Phase of the k-th interval: golden-ratio steps spread the phases of equal intervals, so
// that their sample counts grow at different spacings and the triangle count follows the
// spacing in small steps rather than jumps.
double phase(int k) {
  const double x = 0.5 + 0.6180339887498949 * k;
  return x - std::floor(x);
}

// n + 1 samples of [a, b], n = floor((b - a) / h + phase) >= 1, with both ends exact.
std::vector<double> subdivide(double a, double b, double h, double phase) {
  const int n = std::max(1, static_cast<int>(std::floor((b - a) / h + phase)));
  std::vector<double> s(n + 1);
  for (int i = 0; i < n; ++i) s[i] = a + (b - a) * i / n;
  s[n] = b;
  return s;
}

// Samples of an axis broken at `coarse`; at[i] is the sample index of coarse[i]. Interval i
// is subdivided with phase(first_interval + i).
struct AxisSamples {
  std::vector<double> values;
  std::vector<int> at;

  AxisSamples(const std::vector<double>& coarse, double h, int first_interval) {
    for (std::size_t i = 0; i + 1 < coarse.size(); ++i) {
      at.push_back(static_cast<int>(values.size()));
      std::vector<double> s =
          subdivide(coarse[i], coarse[i + 1], h, phase(first_interval + static_cast<int>(i)));
      values.insert(values.end(), s.begin(), s.end() - 1);
    }
    at.push_back(static_cast<int>(values.size()));
    values.push_back(coarse.back());
  }
  // The samples from coarse[i0] to coarse[i1], both included.
  std::vector<double> slice(int i0, int i1) const {
    return {values.begin() + at[i0], values.begin() + at[i1] + 1};
  }
  std::vector<double> all() const { return values; }
  double coarse(int i) const { return values[at[i]]; }
};

struct PointHash {
  std::size_t operator()(const Point& p) const {
    std::uint64_t h = 0;
    for (double x : p) {
      std::uint64_t bits;
      std::memcpy(&bits, &x, sizeof bits);
      h = (h ^ bits) * 0x9E3779B97F4A7C15ull;
      h ^= h >> 29;
    }
    return static_cast<std::size_t>(h);
  }
};

Mesh triangulate(const std::vector<Rect>& rects) {
  Mesh mesh;
  std::unordered_map<Point, int, PointHash> index;
  std::vector<int> grid;
  for (const Rect& r : rects) {
    const int nu = static_cast<int>(r.u.size()), nv = static_cast<int>(r.v.size());
    grid.resize(static_cast<std::size_t>(nu) * nv);
    for (int j = 0; j < nv; ++j) {
      for (int i = 0; i < nu; ++i) {
        Point p;
        p[r.axis] = r.c;
        p[(r.axis + 1) % 3] = r.u[i];
        p[(r.axis + 2) % 3] = r.v[j];
        auto it = index.emplace(p, static_cast<int>(mesh.V.size())).first;
        if (it->second == static_cast<int>(mesh.V.size())) mesh.V.push_back(p);
        grid[j * nu + i] = it->second;
      }
    }
    // (u, v) is counter-clockwise about +e_axis; flip for an outward -e_axis.
    const int code = 2 * r.axis + (r.positive ? 1 : 0);
    for (int j = 0; j + 1 < nv; ++j) {
      for (int i = 0; i + 1 < nu; ++i) {
        const int a = grid[j * nu + i], b = grid[j * nu + i + 1];
        const int c = grid[(j + 1) * nu + i + 1], d = grid[(j + 1) * nu + i];
        if (r.positive) {
          mesh.F.push_back({a, b, c});
          mesh.F.push_back({a, c, d});
        } else {
          mesh.F.push_back({a, c, b});
          mesh.F.push_back({a, d, c});
        }
        mesh.normal.push_back(code);
        mesh.normal.push_back(code);
      }
    }
  }
  return mesh;
}

double triangle_count(const std::vector<Rect>& rects) {
  double count = 0.0;
  for (const Rect& r : rects) count += 2.0 * (r.u.size() - 1) * (r.v.size() - 1);
  return count;
}

// Sample spacing whose triangle count is closest to the target. The count falls in steps as
// the spacing grows, so bisect (in log scale) between spacings above and below the target.
template <class RectsAt>
double choose_spacing(const RectsAt& rects_at, int target) {
  double area = 0.0;
  for (const Rect& r : rects_at(kInf))
    area += (r.u.back() - r.u.front()) * (r.v.back() - r.v.front());
  const double square = std::sqrt(2.0 * area / target);  // square cells covering the area
  double fine = square / 8, coarse = square * 8;
  for (int it = 0; it < 40; ++it) {
    const double mid = std::sqrt(fine * coarse);
    (triangle_count(rects_at(mid)) > target ? fine : coarse) = mid;
  }
  const double error_fine = std::abs(triangle_count(rects_at(fine)) - target);
  return error_fine < std::abs(triangle_count(rects_at(coarse)) - target) ? fine : coarse;
}

// ---- Topology of a polycube mesh: validation and truth ------------------------------------

struct UnionFind {
  std::vector<int> parent;
  explicit UnionFind(int n) : parent(n) { std::iota(parent.begin(), parent.end(), 0); }
  int find(int x) {
    while (parent[x] != x) x = parent[x] = parent[parent[x]];
    return x;
  }
  void unite(int a, int b) { parent[find(a)] = find(b); }
};

struct Topology {
  std::string failure;  // empty when the mesh is one closed manifold polycube surface
  int nodes = 0, arcs = 0, patches = 0, genus = 0, inner_loops = 0;
  std::vector<int> corner_vertices;
  std::vector<std::array<int, 2>> seams;  // crease edges, (low, high), sorted
  double min_arc_length = kInf;
};

// Half-edge h = 3t + k runs from F[t][k] to F[t][(k + 1) % 3].
int origin(const Mesh& m, int h) { return m.F[h / 3][h % 3]; }
int dest(const Mesh& m, int h) { return m.F[h / 3][(h % 3 + 1) % 3]; }
int prev(int h) { return 3 * (h / 3) + (h % 3 + 2) % 3; }

// Opposite half-edge of each half-edge; empty unless every edge has exactly two triangles
// traversing it in opposite directions.
std::vector<int> opposite_half_edges(const Mesh& m) {
  const std::uint64_t nv = m.V.size();
  std::vector<std::pair<std::uint64_t, int>> keyed(3 * m.F.size());
  for (int h = 0; h < static_cast<int>(keyed.size()); ++h) {
    const std::uint64_t a = origin(m, h), b = dest(m, h);
    keyed[h] = {std::min(a, b) * nv + std::max(a, b), h};
  }
  std::sort(keyed.begin(), keyed.end());
  std::vector<int> opp(keyed.size(), -1);
  for (std::size_t i = 0; i < keyed.size(); i += 2) {
    const bool pair = i + 1 < keyed.size() && keyed[i + 1].first == keyed[i].first &&
                      (i + 2 == keyed.size() || keyed[i + 2].first != keyed[i].first);
    if (!pair) return {};
    const int h = keyed[i].second, g = keyed[i + 1].second;
    if (origin(m, h) != dest(m, g)) return {};
    opp[h] = g;
    opp[g] = h;
  }
  return opp;
}

// True when the triangles around every vertex form one fan.
bool single_fan_per_vertex(const Mesh& m, const std::vector<int>& opp) {
  std::vector<char> seen(opp.size(), 0), has_fan(m.V.size(), 0);
  for (int h = 0; h < static_cast<int>(opp.size()); ++h) {
    if (seen[h]) continue;
    const int v = origin(m, h);
    if (has_fan[v]) return false;
    has_fan[v] = 1;
    for (int g = h; !seen[g]; g = opp[prev(g)]) seen[g] = 1;
  }
  return true;
}

bool is_crease(const Mesh& m, const std::vector<int>& opp, int h) {
  return m.normal[h / 3] != m.normal[opp[h] / 3];
}

// Patches (flat regions between creases) and the sum over them of (boundary loops - 1), from
// each planar patch's Euler characteristic 2 - loops.
void measure_patches(const Mesh& m, const std::vector<int>& opp, Topology& t) {
  const int nf = static_cast<int>(m.F.size());
  UnionFind uf(nf);
  for (int h = 0; h < 3 * nf; ++h)
    if (!is_crease(m, opp, h)) uf.unite(h / 3, opp[h] / 3);
  std::vector<int> patch(nf, -1), root_patch(nf, -1);
  for (int f = 0; f < nf; ++f) {
    int& p = root_patch[uf.find(f)];
    if (p < 0) p = t.patches++;
    patch[f] = p;
  }
  std::vector<long long> chi(t.patches, 0);
  for (int f = 0; f < nf; ++f) ++chi[patch[f]];
  for (int h = 0; h < 3 * nf; ++h) {  // each half-edge is half an edge of its own patch
    if (origin(m, h) < dest(m, h) || is_crease(m, opp, h)) --chi[patch[h / 3]];
  }
  std::vector<std::uint64_t> patch_vertex(3 * nf);
  for (int h = 0; h < 3 * nf; ++h)
    patch_vertex[h] = static_cast<std::uint64_t>(patch[h / 3]) * m.V.size() + origin(m, h);
  std::sort(patch_vertex.begin(), patch_vertex.end());
  patch_vertex.erase(std::unique(patch_vertex.begin(), patch_vertex.end()), patch_vertex.end());
  for (std::uint64_t pv : patch_vertex) ++chi[pv / m.V.size()];
  for (long long c : chi) {
    if (c > 1) {
      t.failure = "a patch that is not a planar region";
      return;
    }
    t.inner_loops += static_cast<int>(1 - c);
  }
}

// Arcs: seam chains walked from every corner; each arc is found once from either end.
void measure_arcs(const Mesh& m, const std::vector<int>& degree, Topology& t) {
  std::vector<int> start(m.V.size() + 1, 0), nbr(2 * t.seams.size());
  for (std::size_t v = 0; v < m.V.size(); ++v) start[v + 1] = start[v] + degree[v];
  std::vector<int> fill(start.begin(), start.end() - 1);
  for (const auto& s : t.seams) {
    nbr[fill[s[0]]++] = s[1];
    nbr[fill[s[1]]++] = s[0];
  }
  std::size_t walked = 0;
  int walks = 0;
  for (int c : t.corner_vertices) {
    for (int e = start[c]; e < start[c + 1]; ++e) {
      int before = c, at = nbr[e];
      for (++walked; degree[at] == 2; ++walked) {
        const int next = nbr[start[at]] == before ? nbr[start[at] + 1] : nbr[start[at]];
        before = at;
        at = next;
      }
      if (at == c) {
        t.failure = "an arc from a corner back to itself";
        return;
      }
      double len2 = 0.0;
      for (int k = 0; k < 3; ++k) len2 += std::pow(m.V[at][k] - m.V[c][k], 2);
      t.min_arc_length = std::min(t.min_arc_length, std::sqrt(len2));
      ++walks;
    }
  }
  if (walked != 2 * t.seams.size()) t.failure = "a closed crease without corners";
  t.arcs = walks / 2;
}

Topology analyze(const Mesh& m) {
  Topology t;
  auto fail = [&t](const char* why) {
    t.failure = why;
    return t;
  };
  const std::vector<int> opp = opposite_half_edges(m);
  if (opp.empty()) return fail("open, non-manifold or inconsistently oriented edges");
  if (!single_fan_per_vertex(m, opp)) return fail("a non-manifold vertex");

  UnionFind components(static_cast<int>(m.F.size()));
  for (int h = 0; h < static_cast<int>(opp.size()); ++h) components.unite(h / 3, opp[h] / 3);
  for (int f = 0; f < static_cast<int>(m.F.size()); ++f)
    if (components.find(f) != components.find(0)) return fail("several components");

  const long long faces = static_cast<long long>(m.F.size());
  const long long chi = static_cast<long long>(m.V.size()) - 3 * faces / 2 + faces;
  t.genus = static_cast<int>((2 - chi) / 2);

  std::vector<int> degree(m.V.size(), 0);
  for (int h = 0; h < static_cast<int>(opp.size()); ++h) {
    if (origin(m, h) < dest(m, h) && is_crease(m, opp, h)) {
      t.seams.push_back({origin(m, h), dest(m, h)});
      ++degree[origin(m, h)];
      ++degree[dest(m, h)];
    }
  }
  std::sort(t.seams.begin(), t.seams.end());
  for (int v = 0; v < static_cast<int>(m.V.size()); ++v) {
    if (degree[v] > 3) return fail("a corner with more than three edges");
    if (degree[v] == 3) t.corner_vertices.push_back(v);
  }
  t.nodes = static_cast<int>(t.corner_vertices.size());

  measure_patches(m, opp, t);
  if (t.failure.empty()) measure_arcs(m, degree, t);
  const bool identities = 3 * t.nodes == 2 * t.arcs &&
      t.arcs == 3 * t.patches - 3 * t.inner_loops - 6 + 6 * t.genus;
  if (t.failure.empty() && !identities) t.failure = "polycube counts violate Euler's formula";
  return t;
}

struct Bounds {
  Point lo{kInf, kInf, kInf}, hi{-kInf, -kInf, -kInf};

  explicit Bounds(const std::vector<Point>& V) {
    for (const Point& p : V) {
      for (int k = 0; k < 3; ++k) {
        lo[k] = std::min(lo[k], p[k]);
        hi[k] = std::max(hi[k], p[k]);
      }
    }
  }
  double extent(int k) const { return hi[k] - lo[k]; }
  double center(int k) const { return 0.5 * (lo[k] + hi[k]); }
  double diagonal() const {
    return std::sqrt(extent(0) * extent(0) + extent(1) * extent(1) + extent(2) * extent(2));
  }
};

// ---- Random layout: boxes on a base block with tunnels ------------------------------------
// Integer coordinates: every polycube edge is at least one unit long, and exact arithmetic
// makes coincident planes intended or rejected, never nearly equal.

struct Box {
  std::array<int, 3> lo, hi;
  bool contains(const Point& p) const {
    for (int k = 0; k < 3; ++k)
      if (p[k] <= lo[k] || p[k] >= hi[k]) return false;
    return true;
  }
};

struct BoxLayout {
  Box base;
  std::vector<Box> tunnels;  // carved from the base only
  std::vector<Box> boxes;    // unioned onto the carved base

  bool solid(const Point& p) const {
    for (const Box& b : boxes)
      if (b.contains(p)) return true;
    if (!base.contains(p)) return false;
    for (const Box& t : tunnels)
      if (t.contains(p)) return false;
    return true;
  }
};

// A tunnel along a random axis through the whole base, at least one unit from its sides.
Box sample_tunnel(Rng& rng, const Box& base) {
  Box t = base;
  const int axis = uniform_int(rng, 0, 2);
  for (int k : {(axis + 1) % 3, (axis + 2) % 3}) {
    const int size = base.hi[k] - base.lo[k];
    const int width = uniform_int(rng, 1, std::min(2, size - 2));
    t.lo[k] = base.lo[k] + uniform_int(rng, 1, size - 1 - width);
    t.hi[k] = t.lo[k] + width;
  }
  return t;
}

// A box sunk one or two units into a random face of the base and sticking out of it. A
// standing box has its footprint strictly inside the face, which gives that face a hole.
Box sample_box(Rng& rng, const Box& base, bool standing) {
  Box b;
  const int axis = uniform_int(rng, 0, 2);
  const bool top = uniform_int(rng, 0, 1) == 1;
  const int out = uniform_int(rng, 1, 3), in = uniform_int(rng, 1, 2);
  b.lo[axis] = top ? base.hi[axis] - in : base.lo[axis] - out;
  b.hi[axis] = top ? base.hi[axis] + out : base.lo[axis] + in;
  for (int k : {(axis + 1) % 3, (axis + 2) % 3}) {
    const int size = base.hi[k] - base.lo[k];
    if (standing) {
      const int width = uniform_int(rng, 1, size - 2);
      b.lo[k] = base.lo[k] + uniform_int(rng, 1, size - 1 - width);
      b.hi[k] = b.lo[k] + width;
    } else {
      b.lo[k] = base.lo[k] + uniform_int(rng, -2, size - 1);
      b.hi[k] = b.lo[k] + uniform_int(rng, std::max(1, -(b.lo[k] - base.lo[k]) + 1), 5);
    }
  }
  return b;
}

BoxLayout sample_box_layout(Rng& rng, const RandomPolycubeOptions& o) {
  BoxLayout layout;
  for (int k = 0; k < 3; ++k) {
    layout.base.lo[k] = 0;
    layout.base.hi[k] = uniform_int(rng, 5, 8);
  }
  for (int i = 0; i < o.genus; ++i) layout.tunnels.push_back(sample_tunnel(rng, layout.base));
  const int boxes = std::max(o.boxes, o.face_with_hole ? 1 : 0);
  for (int i = 0; i < boxes; ++i)
    layout.boxes.push_back(sample_box(rng, layout.base, o.face_with_hole && i == 0));
  return layout;
}

// The boundary of the solid cells of the grid spanned by the coarse coordinates (sorted,
// distinct) per axis; solid(p) says whether the cell with centre p is inside.
template <class Solid>
std::vector<Rect> cell_rects(const std::array<std::vector<double>, 3>& coarse, const Solid& solid_at,
                             double h) {
  const std::array<AxisSamples, 3> samples{AxisSamples(coarse[0], h, 0),
                                           AxisSamples(coarse[1], h, 100),
                                           AxisSamples(coarse[2], h, 200)};
  auto solid = [&](std::array<int, 3> cell) {
    Point center;
    for (int k = 0; k < 3; ++k) {
      if (cell[k] < 0 || cell[k] + 1 >= static_cast<int>(coarse[k].size())) return false;
      center[k] = 0.5 * (coarse[k][cell[k]] + coarse[k][cell[k] + 1]);
    }
    return solid_at(center);
  };

  std::vector<Rect> rects;
  for (int a = 0; a < 3; ++a) {
    const int b = (a + 1) % 3, c = (a + 2) % 3;
    const int na = static_cast<int>(coarse[a].size());
    const int nb = static_cast<int>(coarse[b].size()) - 1;
    const int nc = static_cast<int>(coarse[c].size()) - 1;
    for (int p = 0; p < na; ++p) {
      for (int i = 0; i < nb; ++i) {
        for (int j = 0; j < nc; ++j) {
          std::array<int, 3> cell;
          cell[a] = p;
          cell[b] = i;
          cell[c] = j;
          const bool above = solid(cell);
          --cell[a];
          const bool below = solid(cell);
          if (above == below) continue;
          rects.push_back({a, below, samples[a].coarse(p), samples[b].slice(i, i + 1),
                           samples[c].slice(j, j + 1)});
        }
      }
    }
  }
  return rects;
}

std::array<std::vector<double>, 3> sorted_distinct(std::array<std::vector<double>, 3> coarse) {
  for (auto& c : coarse) {
    std::sort(c.begin(), c.end());
    c.erase(std::unique(c.begin(), c.end()), c.end());
  }
  return coarse;
}

std::vector<Rect> box_rects(const BoxLayout& layout, double h) {
  std::array<std::vector<double>, 3> coarse;
  auto add = [&](const Box& b) {
    for (int k = 0; k < 3; ++k) {
      coarse[k].push_back(b.lo[k]);
      coarse[k].push_back(b.hi[k]);
    }
  };
  add(layout.base);
  for (const Box& b : layout.tunnels) add(b);
  for (const Box& b : layout.boxes) add(b);
  return cell_rects(sorted_distinct(std::move(coarse)),
                    [&](const Point& p) { return layout.solid(p); }, h);
}

// ---- Comb: a bar 1 x 0.3 x 0.2 (longer if the teeth need it) with teeth on top ------------

struct CombLayout {
  std::vector<double> xs;       // breakpoints: 0, tooth 0 from, to, tooth 1 from, ..., length
  std::vector<double> heights;  // above the bar, per tooth
  double depth = 0.3, height = 0.2;

  bool solid(const Point& p) const {
    if (p[0] <= 0 || p[0] >= xs.back() || p[1] <= 0 || p[1] >= depth || p[2] <= 0) return false;
    const size_t i = size_t(std::upper_bound(xs.begin(), xs.end(), p[0]) - xs.begin()) - 1;
    return p[2] < height + (i % 2 == 1 ? heights[i / 2] : 0.0);
  }
};

// Teeth, gaps and tooth heights each `tooth` * [1, 2], from x = 0.1 on.
CombLayout sample_comb_layout(Rng& rng, int teeth, double tooth) {
  CombLayout layout;
  layout.xs = {0.0, 0.1};
  for (int i = 0; i < teeth; ++i) {
    layout.xs.push_back(layout.xs.back() + tooth * uniform(rng, 1, 2));
    layout.heights.push_back(tooth * uniform(rng, 1, 2));
    if (i + 1 < teeth) layout.xs.push_back(layout.xs.back() + tooth * uniform(rng, 1, 2));
  }
  layout.xs.push_back(std::max(1.0, layout.xs.back() + 0.1));
  return layout;
}

std::vector<Rect> comb_rects(const CombLayout& layout, double h) {
  std::array<std::vector<double>, 3> coarse{layout.xs, {0.0, layout.depth}, {0.0, layout.height}};
  for (double t : layout.heights) coarse[2].push_back(layout.height + t);
  return cell_rects(sorted_distinct(std::move(coarse)),
                    [&](const Point& p) { return layout.solid(p); }, h);
}

// ---- Pillar grid: a plate with pillars x pillars pillars standing on it -------------------

struct PillarLayout {
  std::vector<double> xs, ys;  // breakpoints: gap, pillar, gap, ..., pillar, gap
  double plate = 1.0;          // plate thickness
  std::vector<double> heights;  // pillar (i, j) at i * n + j
  int n = 0;
};

PillarLayout sample_pillar_layout(Rng& rng, int n) {
  PillarLayout layout;
  layout.n = n;
  for (auto* axis : {&layout.xs, &layout.ys}) {
    axis->push_back(0.0);
    for (int i = 0; i <= 2 * n; ++i) axis->push_back(axis->back() + uniform(rng, 0.8, 1.2));
  }
  for (int i = 0; i < n * n; ++i) layout.heights.push_back(uniform(rng, 0.5, 3.0));
  return layout;
}

std::vector<Rect> pillar_rects(const PillarLayout& layout, double h) {
  const AxisSamples x(layout.xs, h, 0), y(layout.ys, h, 1000);
  const int m = 2 * layout.n + 1;  // intervals per axis
  const std::vector<double> plate_z = subdivide(0.0, layout.plate, h, 0.5);
  std::vector<Rect> rects = {
      {2, false, 0.0, x.all(), y.all()},
      {0, false, x.coarse(0), y.all(), plate_z},
      {0, true, x.coarse(m), y.all(), plate_z},
      {1, false, y.coarse(0), plate_z, x.all()},
      {1, true, y.coarse(m), plate_z, x.all()},
  };
  for (int i = 0; i < m; ++i) {
    for (int j = 0; j < m; ++j) {
      if (i % 2 == 1 && j % 2 == 1) continue;  // a pillar's footprint
      rects.push_back({2, true, layout.plate, x.slice(i, i + 1), y.slice(j, j + 1)});
    }
  }
  for (int pi = 0; pi < layout.n; ++pi) {
    for (int pj = 0; pj < layout.n; ++pj) {
      const int i = 2 * pi + 1, j = 2 * pj + 1;
      const int k = pi * layout.n + pj;
      const std::vector<double> z =
          subdivide(layout.plate, layout.plate + layout.heights[k], h, phase(2000 + k));
      const std::vector<double> xi = x.slice(i, i + 1), yj = y.slice(j, j + 1);
      rects.push_back({0, false, x.coarse(i), yj, z});
      rects.push_back({0, true, x.coarse(i + 1), yj, z});
      rects.push_back({1, false, y.coarse(j), z, xi});
      rects.push_back({1, true, y.coarse(j + 1), z, xi});
      rects.push_back({2, true, z.back(), xi, yj});
    }
  }
  return rects;
}

// ---- Deformation and pose -----------------------------------------------------------------

// Undirected edges, each once: in a closed, consistently oriented mesh every edge is exactly
// one half-edge running from the lower to the higher vertex.
std::vector<std::array<int, 2>> edges(const Mesh& m) {
  std::vector<std::array<int, 2>> e;
  for (const Triangle& t : m.F)
    for (int k = 0; k < 3; ++k)
      if (t[k] < t[(k + 1) % 3]) e.push_back({t[k], t[(k + 1) % 3]});
  return e;
}

// Shortest edge at each vertex.
std::vector<double> shortest_edges(const std::vector<Point>& V,
                                   const std::vector<std::array<int, 2>>& E) {
  std::vector<double> shortest(V.size(), kInf);
  for (const auto& e : E) {
    double len2 = 0.0;
    for (int k = 0; k < 3; ++k) len2 += std::pow(V[e[0]][k] - V[e[1]][k], 2);
    for (int v : e) shortest[v] = std::min(shortest[v], std::sqrt(len2));
  }
  return shortest;
}

// Umbrella smoothing; each step moves a vertex at most a quarter of its shortest edge, so
// the slivers of a coarse mesh do not fold.
void smooth(std::vector<Point>& V, const std::vector<std::array<int, 2>>& E, double strength) {
  std::vector<Point> sum(V.size());
  std::vector<int> count(V.size());
  for (int it = 0; it < kSmoothIterations; ++it) {
    std::fill(sum.begin(), sum.end(), Point{0, 0, 0});
    std::fill(count.begin(), count.end(), 0);
    for (const auto& e : E) {
      for (int k = 0; k < 3; ++k) {
        sum[e[0]][k] += V[e[1]][k];
        sum[e[1]][k] += V[e[0]][k];
      }
      ++count[e[0]];
      ++count[e[1]];
    }
    const std::vector<double> shortest = shortest_edges(V, E);
    for (std::size_t v = 0; v < V.size(); ++v) {
      Eigen::Vector3d step;
      for (int k = 0; k < 3; ++k) step[k] = strength * (sum[v][k] / count[v] - V[v][k]);
      if (step.norm() > 0.25 * shortest[v]) step *= 0.25 * shortest[v] / step.norm();
      for (int k = 0; k < 3; ++k) V[v][k] += step[k];
    }
  }
}

// Rotates each point about an axis through the bounding-box centre by an angle growing
// linearly along the box's longest extent, `angle` over the whole extent. Along the longest
// extent the Jacobian determinant stays >= 1 - angle / 2, so nothing folds for angle < 2.
void bend(std::vector<Point>& V, double angle, Rng& rng) {
  const Bounds box(V);
  int along = 0;
  for (int k = 1; k < 3; ++k)
    if (box.extent(k) > box.extent(along)) along = k;
  const int about = (along + uniform_int(rng, 1, 2)) % 3, third = 3 - along - about;
  for (Point& p : V) {
    const double t = angle * ((p[along] - box.lo[along]) / box.extent(along) - 0.5);
    const double a = p[along] - box.center(along), b = p[third] - box.center(third);
    p[along] = box.center(along) + std::cos(t) * a - std::sin(t) * b;
    p[third] = box.center(third) + std::sin(t) * a + std::cos(t) * b;
  }
}

// Moves each vertex along its area-weighted normal by up to amplitude * mean edge length,
// but at most a quarter of its shortest edge, so slivers of a coarse mesh do not fold.
void add_noise(std::vector<Point>& V, const Mesh& m, const std::vector<std::array<int, 2>>& E,
               double amplitude, Rng& rng) {
  double mean = 0.0;
  for (const auto& e : E) {
    double len2 = 0.0;
    for (int k = 0; k < 3; ++k) len2 += std::pow(V[e[0]][k] - V[e[1]][k], 2);
    mean += std::sqrt(len2) / E.size();
  }
  const std::vector<double> shortest = shortest_edges(V, E);
  std::vector<Eigen::Vector3d> normal(V.size(), Eigen::Vector3d::Zero());
  for (const Triangle& t : m.F) {
    const Eigen::Vector3d a(V[t[0]].data()), b(V[t[1]].data()), c(V[t[2]].data());
    const Eigen::Vector3d n = (b - a).cross(c - a);
    for (int v : t) normal[v] += n;
  }
  for (std::size_t v = 0; v < V.size(); ++v) {
    const double reach = std::min(amplitude * mean, 0.25 * shortest[v]);
    const Eigen::Vector3d d = normal[v].normalized() * (reach * uniform(rng, -1, 1));
    for (int k = 0; k < 3; ++k) V[v][k] += d[k];
  }
}

struct Pose {
  Eigen::Matrix3d rotation = Eigen::Matrix3d::Identity();
  double scale = 1.0;
  Eigen::Vector3d translation = Eigen::Vector3d::Zero();
};

// Uniform rotation (Shoemake's unit quaternion), log-uniform scale in [0.2, 5], translation
// in [-2, 2]^3.
Pose sample_pose(Rng& rng) {
  const double u1 = uniform01(rng), u2 = 2 * kPi * uniform01(rng);
  const double u3 = 2 * kPi * uniform01(rng);
  const Eigen::Quaterniond q(std::sqrt(u1) * std::cos(u3), std::sqrt(1 - u1) * std::sin(u2),
                             std::sqrt(1 - u1) * std::cos(u2), std::sqrt(u1) * std::sin(u3));
  Pose pose;
  pose.rotation = q.normalized().toRotationMatrix();
  pose.scale = std::exp(uniform(rng, std::log(0.2), std::log(5.0)));
  for (int k = 0; k < 3; ++k) pose.translation[k] = uniform(rng, -2.0, 2.0);
  return pose;
}

RowMatrixX3d apply_pose(const std::vector<Point>& V, const Pose& pose) {
  RowMatrixX3d out(V.size(), 3);
  for (std::size_t v = 0; v < V.size(); ++v) {
    const Eigen::Vector3d p(V[v].data());
    out.row(v) = (pose.scale * pose.rotation * p + pose.translation).transpose();
  }
  return out;
}

// Centres the bounding box at the origin and scales it to a unit diagonal.
void normalize(std::vector<Point>& V) {
  const Bounds box(V);
  const double diagonal = box.diagonal();
  for (Point& p : V)
    for (int k = 0; k < 3; ++k) p[k] = (p[k] - box.center(k)) / diagonal;
}

// ---- Public entry -------------------------------------------------------------------------

void validate(const RandomPolycubeOptions& o) {
  auto require = [](bool ok, const char* what) {
    if (!ok) throw std::invalid_argument(std::string("random_polycube: ") + what);
  };
  require(o.genus >= 0 && o.genus <= 3, "genus must be in 0..3");
  require(o.boxes >= 0 && o.boxes <= 20, "boxes must be in 0..20");
  require(o.pillars >= 0 && o.pillars <= 100, "pillars must be in 0..100");
  require(o.teeth >= 0 && o.teeth <= 10000, "teeth must be in 0..10,000");
  require(o.tooth >= 1e-6 && o.tooth <= 0.1, "tooth must be in [1e-6, 0.1]");
  require(o.target_triangles >= 12 && o.target_triangles <= 20000000,
          "target_triangles must be in 12..20,000,000");
  require(o.smooth >= 0.0 && o.smooth <= 1.0, "smooth must be in [0, 1]");
  require(std::abs(o.bend) < 2.0, "|bend| must be below 2 radians");
  require(o.noise >= 0.0 && o.noise <= 1.0, "noise must be in [0, 1]");
}

// Resamples the layout until its coarse surface is one closed manifold polycube of the
// requested genus, with a face with a hole if asked and no arc shorter than 5% of the diagonal.
BoxLayout sample_valid_box_layout(Rng& rng, const RandomPolycubeOptions& o) {
  for (int attempt = 0; attempt < kMaxAttempts; ++attempt) {
    BoxLayout layout = sample_box_layout(rng, o);
    const Mesh coarse = triangulate(box_rects(layout, kInf));
    const Topology t = analyze(coarse);
    if (t.failure.empty() && t.genus == o.genus && (!o.face_with_hole || t.inner_loops > 0) &&
        t.min_arc_length >= kMinArcFraction * Bounds(coarse.V).diagonal())
      return layout;
  }
  throw std::runtime_error("random_polycube: no valid layout found");
}

// The exact polycube surface of the options' layout at the requested resolution.
Mesh exact_surface(const RandomPolycubeOptions& o, Rng& rng) {
  std::vector<Rect> rects;
  if (o.teeth > 0) {
    const CombLayout layout = sample_comb_layout(rng, o.teeth, o.tooth);
    auto rects_at = [&layout](double h) { return comb_rects(layout, h); };
    rects = rects_at(choose_spacing(rects_at, o.target_triangles));
  } else if (o.pillars > 0) {
    const PillarLayout layout = sample_pillar_layout(rng, o.pillars);
    auto rects_at = [&layout](double h) { return pillar_rects(layout, h); };
    rects = rects_at(choose_spacing(rects_at, o.target_triangles));
  } else {
    const BoxLayout layout = sample_valid_box_layout(rng, o);
    auto rects_at = [&layout](double h) { return box_rects(layout, h); };
    rects = rects_at(choose_spacing(rects_at, o.target_triangles));
  }
  return triangulate(rects);
}

RandomPolycube assemble(const Mesh& mesh, const std::vector<Point>& corners, const Topology& t,
                        const Pose& pose) {
  RandomPolycube out;
  out.V = apply_pose(mesh.V, pose);
  out.corners = apply_pose(corners, pose);
  out.F.resize(mesh.F.size(), 3);
  for (std::size_t f = 0; f < mesh.F.size(); ++f)
    for (int k = 0; k < 3; ++k) out.F(f, k) = mesh.F[f][k];
  out.seams.resize(t.seams.size(), 2);
  for (std::size_t s = 0; s < t.seams.size(); ++s) {
    out.seams(s, 0) = t.seams[s][0];
    out.seams(s, 1) = t.seams[s][1];
  }
  out.corner_vertices = t.corner_vertices;
  out.nodes = t.nodes;
  out.arcs = t.arcs;
  out.patches = t.patches;
  out.genus = t.genus;
  out.inner_loops = t.inner_loops;
  out.rotation = pose.rotation;
  out.scale = pose.scale;
  out.translation = pose.translation;
  return out;
}

}  // namespace

RandomPolycube random_polycube(const RandomPolycubeOptions& o) {
  validate(o);
  // Separate streams, so that the layout and pose do not depend on the deformation options.
  Rng layout_rng(o.seed), deform_rng(o.seed ^ 0x5DEECE66Dull), pose_rng(o.seed ^ 0xB5297A4Dull);

  Mesh mesh = exact_surface(o, layout_rng);
  const Topology t = analyze(mesh);
  POLYCUBE_REQUIRE(t.failure.empty(), "generated polycube is invalid: " + t.failure);
  normalize(mesh.V);
  std::vector<Point> corners;
  for (int v : t.corner_vertices) corners.push_back(mesh.V[v]);

  const std::vector<std::array<int, 2>> E = edges(mesh);
  if (o.smooth > 0.0) smooth(mesh.V, E, o.smooth);
  if (o.bend != 0.0) bend(mesh.V, o.bend, deform_rng);
  if (o.noise > 0.0) add_noise(mesh.V, mesh, E, o.noise, deform_rng);
  const Pose pose = o.random_pose ? sample_pose(pose_rng) : Pose{};
  return assemble(mesh, corners, t, pose);
}

}  // namespace polycube
