// Test inputs built from the shared random-polycube generator, and small edits that break them
// in one specific way for the negative tests.
#pragma once

#include "polycube/coloring.h"
#include "polycube/layout_graph.h"
#include "polycube/random_polycube.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <initializer_list>
#include <map>
#include <set>
#include <string>
#include <utility>
#include <vector>

namespace polycube::testing {

// data/meshes/<name>.off of Debian's libcgal-demo, extracted by CMake at configure time.
inline std::string cgal_mesh(const std::string& name) { return std::string(POLYCUBE_CGAL_DIR) + "/" + name + ".off"; }

struct Mesh {
  RowMatrixX3d V;
  RowMatrixX3i F;
  RowMatrixX2i S;
};

inline Mesh from(const RandomPolycube& r) { return {r.V, r.F, r.seams}; }

// A plain box (6 faces, 8 corners), unposed: the base of most negative tests.
inline RandomPolycube box(int target_triangles = 2000, std::uint64_t seed = 3) {
  RandomPolycubeOptions o;
  o.seed = seed;
  o.boxes = 0;
  o.face_with_hole = false;
  o.random_pose = false;
  o.target_triangles = target_triangles;
  return random_polycube(o);
}

// The generator's options for `seed` and `genus` at about `target_triangles`, randomly posed,
// smoothed, bent and noised by these amounts (0: not deformed).
inline RandomPolycubeOptions generator_options(std::uint64_t seed, int genus, int target_triangles = 3000,
                                               double smooth = 0, double bend = 0, double noise = 0) {
  RandomPolycubeOptions o;
  o.seed = seed, o.genus = genus, o.target_triangles = target_triangles;
  o.smooth = smooth, o.bend = bend, o.noise = noise;
  return o;
}

// The moderate deformation most tests use: smoothed, bent and noised, randomly posed.
inline RandomPolycube deformed(std::uint64_t seed, int genus, int target_triangles = 3000,
                               double noise = 0.1) {
  return random_polycube(generator_options(seed, genus, target_triangles, 0.4, 0.3, noise));
}

// F with every triangle's winding reversed: the same surface, facing inward.
inline RowMatrixX3i reversed_winding(const RowMatrixX3i& F) {
  RowMatrixX3i out = F;
  out.col(1).swap(out.col(2));
  return out;
}

inline double diagonal(const RowMatrixX3d& V) {
  return (V.colwise().maxCoeff() - V.colwise().minCoeff()).norm();
}

inline std::vector<std::vector<int>> vertex_neighbours(const Mesh& m) {
  std::vector<std::set<int>> n(m.V.rows());
  for (int f = 0; f < m.F.rows(); ++f)
    for (int i = 0; i < 3; ++i) {
      n[m.F(f, i)].insert(m.F(f, (i + 1) % 3));
      n[m.F(f, (i + 1) % 3)].insert(m.F(f, i));
    }
  std::vector<std::vector<int>> out(n.size());
  for (size_t v = 0; v < n.size(); ++v) out[v].assign(n[v].begin(), n[v].end());
  return out;
}

inline std::vector<int> seam_degree(const Mesh& m) {
  std::vector<int> d(m.V.rows(), 0);
  for (int s = 0; s < m.S.rows(); ++s) ++d[m.S(s, 0)], ++d[m.S(s, 1)];
  return d;
}

inline void add_seams(Mesh& m, const std::vector<int>& path) {
  const Eigen::Index old = m.S.rows();
  m.S.conservativeResize(old + Eigen::Index(path.size()) - 1, 2);
  for (size_t k = 0; k + 1 < path.size(); ++k) m.S.row(old + k) << path[k], path[k + 1];
}

// Shortest edge path from `from` to any vertex accepted by `goal`, through vertices accepted
// by `pass` (the goal itself need not pass). Empty if none.
template <class Pass, class Goal>
std::vector<int> edge_path(const Mesh& m, int from, Pass pass, Goal goal) {
  const auto nb = vertex_neighbours(m);
  std::vector<int> parent(m.V.rows(), -2);
  std::vector<int> queue = {from};
  parent[from] = -1;
  for (size_t q = 0; q < queue.size(); ++q) {
    const int v = queue[q];
    if (v != from && goal(v)) {
      std::vector<int> path;
      for (int u = v; u >= 0; u = parent[u]) path.push_back(u);
      std::reverse(path.begin(), path.end());
      return path;
    }
    if (v != from && !pass(v)) continue;
    for (int u : nb[v])
      if (parent[u] == -2) parent[u] = v, queue.push_back(u);
  }
  return {};
}

// A vertex of seam degree 0 whose neighbours have seam degree 0 too (deep inside a patch).
inline int interior_vertex(const Mesh& m) {
  const auto deg = seam_degree(m);
  const auto nb = vertex_neighbours(m);
  for (int v = 0; v < m.V.rows(); ++v) {
    if (deg[v]) continue;
    bool deep = true;
    for (int u : nb[v]) deep = deep && deg[u] == 0;
    for (int u : nb[v])
      for (int w : nb[u]) deep = deep && deg[w] == 0;
    if (deep) return v;
  }
  return -1;
}

// The one-ring of vertex c in counter-clockwise order (its link: a closed loop around c).
inline std::vector<int> vertex_link(const Mesh& m, int c) {
  std::map<int, int> next;  // around c: F(f,i+1) -> F(f,i+2) for triangles with F(f,i) == c
  for (int f = 0; f < m.F.rows(); ++f)
    for (int i = 0; i < 3; ++i)
      if (m.F(f, i) == c) next[m.F(f, (i + 1) % 3)] = m.F(f, (i + 2) % 3);
  std::vector<int> ring = {next.begin()->first};
  while (next[ring.back()] != ring.front()) ring.push_back(next[ring.back()]);
  return ring;
}

// A closed, oriented quad surface (#Q by 4): every directed edge once and its reverse once, so
// every edge in exactly two quads.
template <class Quads>
void expect_closed_oriented(const Quads& Q) {
  std::map<std::pair<int, int>, int> directed;
  for (int q = 0; q < Q.rows(); ++q)
    for (int k = 0; k < 4; ++k) ++directed[{Q(q, k), Q(q, (k + 1) % 4)}];
  int bad = 0;
  for (const auto& [e, count] : directed) bad += count != 1 || directed.count({e.second, e.first}) != 1;
  EXPECT_EQ(bad, 0);
}

// The first error's message, for failure output ("" when there is none).
inline std::string first_message(const Report& r) { return r.errors.empty() ? "" : r.errors[0].message; }

inline bool has_code(const Report& r, ErrorCode code) {
  for (const Error& e : r.errors)
    if (e.code == code) return true;
  return false;
}

// Each of `edits` alone, on default Options, is refused by `stage` (Options -> its Report) with
// InvalidArgument; a failure names the edit by its index.
template <class Options, class Stage>
void expect_each_refused(Stage&& stage, std::initializer_list<void (*)(Options&)> edits) {
  int k = 0;
  for (const auto edit : edits) {
    Options o;
    edit(o);
    EXPECT_TRUE(has_code(stage(o), ErrorCode::InvalidArgument)) << "edit " << k++;
  }
}

// A generated mesh with its layout graph and arc colouring, each stage expected to succeed.
struct Staged {
  RandomPolycube mesh;
  LayoutGraph graph;
  Coloring coloring;
};

inline Staged staged(const RandomPolycube& r) {
  LayoutGraphResult g = build_layout_graph(r.V, r.F, r.seams);
  EXPECT_TRUE(g.report.ok()) << first_message(g.report);
  ColoringResult c = color_arcs(g.graph, r.V, r.F);
  EXPECT_TRUE(c.report.ok()) << first_message(c.report);
  return {r, std::move(g.graph), std::move(c.coloring)};
}

inline const Error* find_code(const Report& r, ErrorCode code) {
  for (const Error& e : r.errors)
    if (e.code == code) return &e;
  return nullptr;
}

}  // namespace polycube::testing
