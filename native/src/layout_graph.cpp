#include "polycube/layout_graph.h"

#include "detail/mesh_topology.h"
#include "detail/unit_scale.h"

#include <Eigen/Geometry>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <numeric>
#include <sstream>

namespace polycube {

using detail::MeshTopology;

namespace {

template <class... Args>
std::string cat(const Args&... args) {
  std::ostringstream s;
  (s << ... << args);
  return s.str();
}

// Indices listed in a message are capped so the line stays readable.
std::string list_ids(const std::vector<int>& ids, size_t cap = 8) {
  std::ostringstream s;
  for (size_t i = 0; i < ids.size() && i < cap; ++i) s << (i ? ", " : "") << ids[i];
  if (ids.size() > cap) s << ", ... (" << ids.size() << " in all)";
  return s.str();
}

// Vertex pairs the same way: "(0, 5), (2, 7)".
std::string list_pairs(const std::vector<std::pair<int, int>>& pairs, size_t cap = 8) {
  std::ostringstream s;
  for (size_t i = 0; i < pairs.size() && i < cap; ++i)
    s << (i ? ", " : "") << "(" << pairs[i].first << ", " << pairs[i].second << ")";
  if (pairs.size() > cap) s << ", ... (" << pairs.size() << " in all)";
  return s.str();
}

// ---------------------------------------------------------------------------------------------
// Mesh checks
// ---------------------------------------------------------------------------------------------

// Structural checks that must pass before topology can be built at all.
bool check_arrays(const RowMatrixX3d& V, const RowMatrixX3i& F, const RowMatrixX2i& S,
                  Report& report) {
  if (V.rows() == 0 || F.rows() == 0) {
    report.add({ErrorCode::EmptyMesh,
                cat("the mesh is empty (", V.rows(), " vertices, ", F.rows(), " triangles)"),
                {}, {}, {}, {}, {}});
    return false;
  }
  const int nv = int(V.rows());
  std::vector<int> bad_faces;
  if (F.minCoeff() < 0 || F.maxCoeff() >= nv)
    for (int f = 0; f < F.rows(); ++f)
      for (int i = 0; i < 3; ++i)
        if (F(f, i) < 0 || F(f, i) >= nv) { bad_faces.push_back(f); break; }
  if (!bad_faces.empty())
    report.add({ErrorCode::IndexOutOfRange,
                cat(bad_faces.size(), " triangle(s) use a vertex index outside 0..", nv - 1,
                    ": triangles ", list_ids(bad_faces)),
                {}, {}, bad_faces, {}, {}});
  std::vector<std::pair<int, int>> bad_seams;
  for (int s = 0; s < S.rows(); ++s)
    if (S(s, 0) < 0 || S(s, 0) >= nv || S(s, 1) < 0 || S(s, 1) >= nv)
      bad_seams.emplace_back(S(s, 0), S(s, 1));
  if (!bad_seams.empty())
    report.add({ErrorCode::IndexOutOfRange,
                cat(bad_seams.size(), " seam edge(s) use a vertex index outside 0..", nv - 1),
                {}, bad_seams, {}, {}, {}});
  if (std::optional<Error> e = bad_vertices(V)) report.add(std::move(*e));
  return report.ok();
}

// Vertices without an outgoing half-edge: in no triangle, ascending.
std::vector<int> loose_vertices(const MeshTopology& t) {
  std::vector<int> loose;
  for (int v = 0; v < t.num_vertices; ++v)
    if (t.out_start[v + 1] == t.out_start[v]) loose.push_back(v);
  return loose;
}

// A  #F by 3 triangle_area_vectors(V, F);  loose  loose_vertices
void check_degenerate(const RowMatrixX3d& V, const RowMatrixX3i& F, const RowMatrixX3d& A,
                      const std::vector<int>& loose, double rel_area, Report& report) {
  const auto [lo, hi] = surface_box(V, loose);
  const double diag = (hi - lo).norm();
  const double min_area2 = 2.0 * rel_area * diag * diag;
  std::vector<int> faces;
  for (int f = 0; f < F.rows(); ++f) {
    const bool repeated = F(f, 0) == F(f, 1) || F(f, 1) == F(f, 2) || F(f, 0) == F(f, 2);
    if (repeated || A.row(f).norm() <= min_area2) faces.push_back(f);
  }
  if (!faces.empty())
    report.add({ErrorCode::DegenerateTriangle,
                cat(faces.size(), " triangle(s) have zero area: ", list_ids(faces)), {}, {},
                faces, {}, {}});
}

// The faces wound against most of their part of the surface. Faces are joined across every
// edge of two triangles, keeping the winding across an edge used both ways and switching it
// across one used twice the same way; of each part, the side with fewer faces is named.
std::vector<int> minority_winding(const MeshTopology& t) {
  const int nf = int(t.F->rows());
  std::vector<int> side(nf, -1), part, out;
  for (int f0 = 0; f0 < nf; ++f0) {
    if (side[f0] >= 0) continue;
    side[f0] = 0;
    part.assign(1, f0);
    int switched = 0;
    for (size_t k = 0; k < part.size(); ++k)
      for (int i = 0; i < 3; ++i) {
        const int h = 3 * part[k] + i, a = t.from(h), b = t.to(h);
        const int ab = t.count(a, b);
        if (ab + t.count(b, a) != 2) continue;
        int g = t.find(b, a);
        for (int j = t.out_start[a]; ab == 2 && j < t.out_start[a + 1]; ++j)
          if (t.out_he[j] != h && t.to(t.out_he[j]) == b) g = t.out_he[j];
        if (side[g / 3] >= 0) continue;
        side[g / 3] = side[part[k]] ^ int(ab == 2);
        switched += side[g / 3];
        part.push_back(g / 3);
      }
    const int fewer = 2 * switched < int(part.size()) ? 1 : 0;
    for (int f : part)
      if (side[f] == fewer) out.push_back(f);
  }
  std::sort(out.begin(), out.end());
  return out;
}

// Boundary, non-manifold and inconsistently oriented edges, one error per kind.
void check_edges(const MeshTopology& t, Report& report) {
  std::vector<std::pair<int, int>> open, nonmanifold, flipped;
  std::vector<int> open_f, nonmanifold_f;
  for (int h = 0; h < int(t.twin.size()); ++h) {
    if (t.twin[h] >= 0) continue;  // a manifold, consistently oriented edge
    const int a = t.from(h), b = t.to(h);
    if (a > b && t.count(b, a) > 0) continue;  // report each undirected edge once, from a < b
    const int ab = t.count(a, b), ba = t.count(b, a);
    if (ab + ba == 1) {
      open.emplace_back(a, b), open_f.push_back(MeshTopology::face(h));
    } else if (ab + ba > 2) {
      if (t.find(a, b) == h) nonmanifold.emplace_back(a, b), nonmanifold_f.push_back(h / 3);
    } else if (ab == 2) {
      if (t.find(a, b) == h) flipped.emplace_back(a, b);
    }
  }
  if (!open.empty())
    report.add({ErrorCode::OpenMesh,
                cat("the mesh is not closed: ", open.size(), " boundary edge(s) ", list_pairs(open),
                    "; fill the holes first"),
                {}, open, open_f, {}, {}});
  if (!nonmanifold.empty())
    report.add({ErrorCode::NonManifoldEdge,
                cat(nonmanifold.size(), " edge(s) are shared by three or more triangles: ",
                    list_pairs(nonmanifold)), {},
                nonmanifold, nonmanifold_f, {}, {}});
  if (flipped.empty()) return;
  const std::vector<int> faces = minority_winding(t);
  report.add({ErrorCode::InconsistentOrientation,
              cat(faces.size(), " triangle(s) are wound against their neighbours (", flipped.size(),
                  " edge(s) run the same way in both triangles): triangles ", list_ids(faces),
                  "; recalculate normals"),
              {}, flipped, faces, {}, {}});
}

// A vertex whose triangles form more than one fan (two cones touching at a point).
void check_vertex_fans(const MeshTopology& t, Report& report) {
  std::vector<int> bad;
  for (int v = 0; v < t.num_vertices; ++v) {
    const int deg = t.out_start[v + 1] - t.out_start[v];
    if (deg == 0) continue;
    int h = t.out_he[t.out_start[v]], steps = 0;
    do {
      h = t.rotate_ccw(h);
      ++steps;
    } while (h >= 0 && h != t.out_he[t.out_start[v]] && steps <= deg);
    if (h >= 0 && steps != deg) bad.push_back(v);
  }
  if (!bad.empty())
    report.add({ErrorCode::NonManifoldVertex,
                cat(bad.size(), " vertex(es) are non-manifold (their triangles form several "
                                "fans): ", list_ids(bad)),
                bad, {}, {}, {}, {}});
}

// Connected components of faces across shared edges, not crossing half-edges marked in `cut`,
// numbered by their first face.
std::vector<int> face_components(const MeshTopology& t, int nf, int& count,
                                 const std::vector<char>& cut) {
  std::vector<int> label(nf, -1), stack;
  count = 0;
  for (int f0 = 0; f0 < nf; ++f0) {
    if (label[f0] >= 0) continue;
    label[f0] = count;
    stack.assign(1, f0);
    while (!stack.empty()) {
      const int f = stack.back();
      stack.pop_back();
      for (int i = 0; i < 3; ++i) {
        const int h = 3 * f + i, g = t.twin[h];
        if (g < 0 || label[g / 3] >= 0) continue;
        if (cut[h]) continue;
        label[g / 3] = count;
        stack.push_back(g / 3);
      }
    }
    ++count;
  }
  return label;
}

// ---------------------------------------------------------------------------------------------
// Graph construction
// ---------------------------------------------------------------------------------------------

// Flat arrays, not a node-based set or a vector per vertex: a grid of 10,000 patches has
// hundreds of thousands of seam edges.
struct Seams {
  std::vector<int> degree;                // #V seam edges at each vertex (any number)
  std::vector<std::array<int, 3>> adj;    // #V the first three seam neighbours, in S's order
  std::vector<char> on_seam;              // #3F: half-edge lies on a seam
};

// Needs a closed, consistently oriented manifold: every edge has both half-edges.
Seams collect_seams(const MeshTopology& t, const RowMatrixX2i& S, Report& report) {
  Seams seams;
  seams.degree.assign(t.num_vertices, 0);
  seams.adj.resize(t.num_vertices);
  seams.on_seam.assign(t.twin.size(), 0);
  std::vector<std::pair<int, int>> missing;
  for (int s = 0; s < S.rows(); ++s) {
    const int a = S(s, 0), b = S(s, 1);
    const int h = a == b ? -1 : t.find(a, b);
    if (h < 0) {
      missing.emplace_back(a, b);
      continue;
    }
    if (seams.on_seam[h]) continue;  // a duplicate, either way round
    seams.on_seam[h] = seams.on_seam[t.twin[h]] = 1;
    for (auto [u, w] : {std::pair{a, b}, std::pair{b, a}})
      if (int& d = seams.degree[u]; d++ < 3) seams.adj[u][d - 1] = w;
  }
  if (!missing.empty())
    report.add({ErrorCode::SeamNotMeshEdge,
                cat(missing.size(), " seam pair(s) are not edges of the mesh: ", list_pairs(missing)), {},
                missing, {}, {}, {}});
  return seams;
}

// The mesh's components from its patches (patch #F of each face, from face_components cut by
// the seams) joined across the seams, instead of labelling the faces again. Components are
// numbered by their first face, as face_components numbers them.
void check_components(const MeshTopology& t, const Seams& seams, const std::vector<int>& patch,
                      int num_patches, Report& report) {
  std::vector<int> root(num_patches);
  std::iota(root.begin(), root.end(), 0);
  const auto find = [&](int p) {
    while (root[p] != p) p = root[p] = root[root[p]];
    return p;
  };
  for (int h = 0; h < int(t.twin.size()); ++h)
    if (seams.on_seam[h]) root[find(patch[h / 3])] = find(patch[t.twin[h] / 3]);
  // Patches are numbered by their first face too, so components follow them in order.
  std::vector<int> component(num_patches, -1), of_patch(num_patches);
  int count = 0;
  for (int p = 0; p < num_patches; ++p) {
    int& c = component[find(p)];
    if (c < 0) c = count++;
    of_patch[p] = c;
  }
  if (count <= 1) return;
  std::vector<int> size(count, 0);
  for (int p : patch) ++size[of_patch[p]];
  const int largest = int(std::max_element(size.begin(), size.end()) - size.begin());
  std::vector<int> faces;
  for (int f = 0; f < int(patch.size()); ++f)
    if (of_patch[patch[f]] != largest) faces.push_back(f);
  report.add({ErrorCode::MultipleComponents,
              cat("the mesh has ", count, " separate parts; keep one closed surface (",
                  faces.size(), " triangles are outside the largest part)"),
              {}, {}, faces, {}, {}});
}

void check_seam_valence(const Seams& seams, Report& report) {
  std::vector<int> ends, crossings;
  for (int v = 0; v < int(seams.degree.size()); ++v) {
    const int d = seams.degree[v];
    if (d == 1) ends.push_back(v);
    if (d >= 4) crossings.push_back(v);
  }
  if (!ends.empty())
    report.add({ErrorCode::BadSeamValence,
                cat(ends.size(), " seam(s) end in the middle of the surface at vertex(es) ",
                    list_ids(ends), "; every seam must run from node to node"),
                ends, {}, {}, {}, {}});
  if (!crossings.empty())
    report.add({ErrorCode::BadSeamValence,
                cat(crossings.size(), " vertex(es) have 4 or more seam edges (",
                    list_ids(crossings), "); a node needs exactly 3"),
                crossings, {}, {}, {}, {}});
}

// Outgoing seam half-edges around vertex v, counter-clockwise from outside.
std::vector<int> seam_halfedges_ccw(const MeshTopology& t, const Seams& seams, int v) {
  std::vector<int> out;
  const int h0 = t.out_he[t.out_start[v]];
  int h = h0;
  do {
    if (seams.on_seam[h]) out.push_back(h);
    h = t.rotate_ccw(h);
  } while (h != h0);
  return out;
}

// Walk the seam chain starting with the step v0 -> v1 until it reaches a node (valence 3).
std::vector<int> walk_chain(const Seams& seams, int v0, int v1) {
  std::vector<int> chain = {v0, v1};
  while (seams.degree[chain.back()] == 2 && chain.back() != v0) {
    const auto& n = seams.adj[chain.back()];
    chain.push_back(n[0] == chain[chain.size() - 2] ? n[1] : n[0]);
  }
  return chain;
}

// Arcs between nodes, in node order and counter-clockwise order at each node; seam loops
// with no node are reported.
void trace_arcs(const MeshTopology& t, const Seams& seams, LayoutGraph& g,
                const std::vector<int>& node_of, Report& report) {
  std::vector<int> arc_of(t.twin.size(), -1);  // #3F the arc of each seam half-edge
  g.node_arcs.assign(g.nodes.size(), {-1, -1, -1});
  std::vector<int> self_loops;
  for (int n = 0; n < g.num_nodes(); ++n) {
    const std::vector<int> hs = seam_halfedges_ccw(t, seams, g.nodes[n]);
    for (int i = 0; i < 3; ++i) {
      if (arc_of[hs[i]] < 0) {
        const int id = g.num_arcs();
        Arc arc;
        arc.vertices = walk_chain(seams, t.from(hs[i]), t.to(hs[i]));
        for (size_t k = 0; k + 1 < arc.vertices.size(); ++k) {
          const int h = t.find(arc.vertices[k], arc.vertices[k + 1]);
          arc_of[h] = arc_of[t.twin[h]] = id;
        }
        arc.u = n;
        arc.v = node_of[arc.vertices.back()];
        if (arc.v == n) self_loops.push_back(id);
        g.arcs.push_back(std::move(arc));
      }
      g.node_arcs[n][i] = arc_of[hs[i]];
    }
  }
  for (int a : self_loops) {
    const Arc& arc = g.arcs[a];
    std::vector<std::pair<int, int>> edges;
    for (size_t k = 0; k + 1 < arc.vertices.size(); ++k)
      edges.emplace_back(arc.vertices[k], arc.vertices[k + 1]);
    report.add({ErrorCode::SelfLoopArc,
                cat("the seam arc starting at vertex ", arc.vertices[0],
                    " returns to the same node; split it with another node"),
                {arc.vertices[0]}, edges, {}, {}, {a}});
  }
  // Seam edges never reached from a node form closed loops without nodes.
  std::vector<char> seen(t.num_vertices, 0);
  for (int v = 0; v < t.num_vertices; ++v) {
    if (seams.degree[v] != 2 || seen[v]) continue;
    if (arc_of[t.find(v, seams.adj[v][0])] >= 0) continue;
    std::vector<int> chain = walk_chain(seams, v, seams.adj[v][0]);
    if (chain.back() != v) continue;  // reaches a bad-valence vertex; reported already
    std::vector<std::pair<int, int>> edges;
    for (size_t k = 0; k + 1 < chain.size(); ++k) {
      seen[chain[k]] = 1;
      edges.emplace_back(chain[k], chain[k + 1]);
    }
    chain.pop_back();
    report.add({ErrorCode::SeamLoopWithoutNode,
                cat("a closed seam loop through vertex ", v, " (", chain.size(),
                    " vertices) has no node; a loop needs nodes where other arcs meet it"),
                chain, edges, {}, {}, {}});
  }
}

// Left and right patches of each arc, loops per patch, node_patches.
void assign_arc_sides(const MeshTopology& t, LayoutGraph& g) {
  for (Arc& arc : g.arcs) {
    const int h = t.find(arc.vertices[0], arc.vertices[1]);
    arc.left = g.face_patch[h / 3];
    arc.right = g.face_patch[t.twin[h] / 3];
  }
}

// Needs arc sides, no self-loops and no same-side arcs.
void build_loops(LayoutGraph& g) {
  g.node_patches.assign(g.nodes.size(), {-1, -1, -1});
  for (int n = 0; n < g.num_nodes(); ++n)
    for (int i = 0; i < 3; ++i) {
      const Arc& arc = g.arcs[g.node_arcs[n][i]];
      // The face counter-clockwise after the outgoing seam half-edge lies left of it.
      g.node_patches[n][i] = arc.u == n && arc.v != n ? arc.left : arc.right;
    }
  // Arc sides (arc, dir) with the patch on the left, chained node to node.
  std::vector<std::array<char, 2>> used(g.arcs.size(), {0, 0});
  for (int a0 = 0; a0 < g.num_arcs(); ++a0)
    for (int d0 : {+1, -1}) {
      if (used[a0][d0 < 0]) continue;
      Loop loop;
      int a = a0, d = d0;
      while (!used[a][d < 0]) {
        used[a][d < 0] = 1;
        const Arc& arc = g.arcs[a];
        loop.arcs.push_back(a);
        loop.dirs.push_back(d);
        loop.nodes.push_back(d > 0 ? arc.u : arc.v);
        const int n = d > 0 ? arc.v : arc.u;
        const auto& na = g.node_arcs[n];
        const int j = int(std::find(na.begin(), na.end(), a) - na.begin());
        a = na[(j + 2) % 3];
        d = g.arcs[a].u == n ? +1 : -1;
      }
      const int p = d0 > 0 ? g.arcs[a0].left : g.arcs[a0].right;
      g.patches[p].loops.push_back(std::move(loop));
    }
}

// Loop area vector from the mesh chain, to pick the outer loop (largest area along the
// patch's mean normal). Inner loops keep arc order for determinism.
void order_loops(const RowMatrixX3d& V, const RowMatrixX3d& normals, LayoutGraph& g) {
  for (int p = 0; p < g.num_patches(); ++p) {
    auto& loops = g.patches[p].loops;
    if (loops.size() < 2) continue;
    std::vector<double> area(loops.size(), 0.0);
    for (size_t l = 0; l < loops.size(); ++l) {
      Eigen::Vector3d A = Eigen::Vector3d::Zero();
      for (size_t i = 0; i < loops[l].arcs.size(); ++i) {
        const auto& vs = g.arcs[loops[l].arcs[i]].vertices;
        for (size_t k = 0; k + 1 < vs.size(); ++k) {
          const size_t a = loops[l].dirs[i] > 0 ? k : vs.size() - 1 - k;
          const size_t b = loops[l].dirs[i] > 0 ? k + 1 : vs.size() - 2 - k;
          A += V.row(vs[a]).cross(V.row(vs[b])).transpose();
        }
      }
      area[l] = A.dot(normals.row(p));
    }
    const size_t outer = std::max_element(area.begin(), area.end()) - area.begin();
    std::rotate(loops.begin(), loops.begin() + outer, loops.begin() + outer + 1);
  }
}

// Euler characteristic per patch from faces, boundary half-edges and interior vertices:
// a disk with b holes has chi = 2 - b; less means a handle.
void check_patch_topology(const MeshTopology& t, const Seams& seams, const LayoutGraph& g,
                          Report& report) {
  const int np = g.num_patches();
  std::vector<long> faces(np, 0), boundary(np, 0), interior(np, 0);
  for (int f = 0; f < int(g.face_patch.size()); ++f) {
    const int p = g.face_patch[f];
    ++faces[p];
    for (int i = 0; i < 3; ++i)
      if (seams.on_seam[3 * f + i]) ++boundary[p];
  }
  for (int v = 0; v < t.num_vertices; ++v)
    if (seams.degree[v] == 0 && t.out_start[v + 1] > t.out_start[v])
      ++interior[g.face_patch[t.out_he[t.out_start[v]] / 3]];
  for (int p = 0; p < np; ++p) {
    const long chi = interior[p] + boundary[p] - (3 * faces[p] + boundary[p]) / 2 + faces[p];
    const long b = long(g.patches[p].loops.size());
    if (chi < 2 - b) {
      const long handles = (2 - b - chi) / 2;
      report.add({ErrorCode::PatchWithHandle,
                  cat("patch ", p, " has ", handles, " handle(s): a face of a polycube must be "
                      "a disk, possibly with holes; add arcs that cut around the handle"),
                  {}, {}, g.patches[p].faces, {p}, {}});
    }
  }
}

void check_arc_sides(const LayoutGraph& g, Report& report) {
  for (int a = 0; a < g.num_arcs(); ++a) {
    const Arc& arc = g.arcs[a];
    if (arc.left != arc.right) continue;
    std::vector<std::pair<int, int>> edges;
    for (size_t k = 0; k + 1 < arc.vertices.size(); ++k)
      edges.emplace_back(arc.vertices[k], arc.vertices[k + 1]);
    report.add({ErrorCode::SameSideArc,
                cat("the arc from vertex ", arc.vertices.front(), " to vertex ",
                    arc.vertices.back(), " has patch ", arc.left,
                    " on both sides; it must separate two different faces"),
                {arc.vertices.front(), arc.vertices.back()}, edges, {}, {arc.left}, {a}});
  }
}

void check_graph(const LayoutGraph& g, Report& report) {
  for (int p = 0; p < g.num_patches(); ++p)
    for (const Loop& loop : g.patches[p].loops) {
      if (loop.nodes.size() % 2 == 0) continue;
      std::vector<int> verts;
      for (int n : loop.nodes) verts.push_back(g.nodes[n]);
      report.add({ErrorCode::OddPatchValence,
                  cat("patch ", p, " has a boundary loop with ", loop.nodes.size(),
                      " corners; every loop needs an even number (Def. 3.1)"),
                  verts, {}, g.patches[p].faces, {p}, loop.arcs});
    }
  if (g.num_patches() < 4)
    report.add({ErrorCode::TooFewPatches,
                cat("the seams cut the surface into ", g.num_patches(),
                    " patch(es); a polycube needs at least 4"),
                {}, {}, {}, {}, {}});
}

}  // namespace

int Patch::valence() const {
  int n = 0;
  for (const Loop& l : loops) n += int(l.nodes.size());
  return n;
}

bool LayoutGraph::euler_check() const {
  return num_arcs() == 3 * num_patches() - 3 * inner_loops - 6 + 6 * genus;
}

bool faces_inward(const RowMatrixX3d& V, const RowMatrixX3i& F) {
  if (const int k = detail::unit_exponent(V, F)) return faces_inward(detail::scaled(V, k), F);  // cubes overflow
  double volume = 0;  // six times the signed volume
  for (int f = 0; f < F.rows(); ++f)
    volume += V.row(F(f, 0)).dot(V.row(F(f, 1)).cross(V.row(F(f, 2))));
  return volume < 0;
}

RowMatrixX3i outward_faces(const RowMatrixX3d& V, const RowMatrixX3i& F) {
  if (!faces_inward(V, F)) return F;
  RowMatrixX3i out = F;
  out.col(1).swap(out.col(2));
  return out;
}

std::pair<Eigen::RowVector3d, Eigen::RowVector3d> surface_box(const RowMatrixX3d& V,
                                                              const std::vector<int>& loose) {
  if (loose.empty()) return {V.colwise().minCoeff(), V.colwise().maxCoeff()};
  Eigen::RowVector3d lo = Eigen::RowVector3d::Constant(INFINITY), hi = -lo;
  for (int v = 0, k = 0; v < V.rows(); ++v) {
    if (k < int(loose.size()) && loose[k] == v) {
      ++k;
      continue;
    }
    lo = lo.cwiseMin(V.row(v)), hi = hi.cwiseMax(V.row(v));
  }
  return {lo, hi};
}

std::optional<Error> bad_vertices(const RowMatrixX3d& V) {
  std::vector<int> bad;
  if (!V.allFinite())  // the rows only then
    for (int v = 0; v < V.rows(); ++v)
      if (!V.row(v).allFinite()) bad.push_back(v);
  if (!bad.empty()) {
    const auto p = V.row(bad[0]);
    return Error{ErrorCode::NonFiniteCoordinate,
                 cat(bad.size(), " vertex(es) have NaN or infinite coordinates: ", list_ids(bad),
                     " (vertex ", bad[0], " is at ", p(0), " ", p(1), " ", p(2), ")"),
                 bad, {}, {}, {}, {}};
  }
  if (V.rows() == 0) return std::nullopt;
  // Any scale is fine (the stages work at unit scale, detail/unit_scale.h); what is refused is
  // an extent no double holds, or one too small for the digits the coordinates have left (a
  // subnormal reach has fewer of them).
  const double extent = detail::box_diagonal(V.colwise().minCoeff(), V.colwise().maxCoeff());
  const double reach = V.cwiseAbs().maxCoeff();
  if (!std::isfinite(extent))
    return Error{ErrorCode::CoordinateRange,
                 cat("the mesh's extent is beyond double's range (coordinates up to ", reach,
                     "); scale it down"),
                 {}, {}, {}, {}, {}};
  if (!detail::distinguishable(extent, reach))
    return Error{ErrorCode::CoordinateRange,
                 extent == 0 ? std::string("the mesh's vertices all lie at one point")
                             : cat("the mesh's extent is only ", extent / reach,
                                   " of its distance from the origin, below ", detail::kMinRelativeExtent,
                                   ": the coordinates' digits cannot tell its vertices apart; "
                                   "move it to the origin"),
                 {}, {}, {}, {}, {}};
  return std::nullopt;
}

RowMatrixX3d triangle_area_vectors(const RowMatrixX3d& V, const RowMatrixX3i& F) {
  RowMatrixX3d A(F.rows(), 3);
  tbb::parallel_for(0, int(F.rows()), [&](int f) {
    A.row(f) = (V.row(F(f, 1)) - V.row(F(f, 0))).cross(V.row(F(f, 2)) - V.row(F(f, 0)));
  });
  return A;
}

RowMatrixX3d patch_mean_normals(const LayoutGraph& graph, const RowMatrixX3d& area_vectors) {
  RowMatrixX3d N = RowMatrixX3d::Zero(graph.num_patches(), 3);
  for (int f = 0; f < area_vectors.rows(); ++f) N.row(graph.face_patch[f]) += area_vectors.row(f);
  for (int p = 0; p < N.rows(); ++p)
    if (N.row(p).norm() > 0) N.row(p).normalize();
  return N;
}

RowMatrixX3d patch_mean_normals(const LayoutGraph& graph, const RowMatrixX3d& V,
                                const RowMatrixX3i& F) {
  return patch_mean_normals(graph, triangle_area_vectors(V, outward_faces(V, F)));
}

LayoutGraphResult build_layout_graph(const RowMatrixX3d& V, const RowMatrixX3i& F,
                                     const RowMatrixX2i& S, const LayoutGraphOptions& options) {
  // At unit scale (squared areas overflow): the graph holds no positions.
  if (const int k = detail::unit_exponent(V, F)) return build_layout_graph(detail::scaled(V, k), F, S, options);
  LayoutGraphResult result;
  Report& report = result.report;
  report.max_errors = options.max_errors;
  if (!check_arrays(V, F, S, report)) return result;

  MeshTopology t = detail::build_topology(F, int(V.rows()));
  std::vector<int>& loose = result.graph.unreferenced;
  loose = loose_vertices(t);
  const RowMatrixX3d area_vectors = triangle_area_vectors(V, F);  // the input's winding
  check_degenerate(V, F, area_vectors, loose, options.degenerate_area, report);
  check_edges(t, report);
  if (!report.ok()) return result;  // fans and components need a closed oriented manifold
  check_vertex_fans(t, report);
  // An inward surface is no error: the graph is that of its reversal, as every later stage is.
  const bool inward = faces_inward(V, F);
  RowMatrixX3i reversed;  // only for an inward mesh: no copy of F on the common path
  if (inward) reversed = outward_faces(V, F), t = detail::build_topology(reversed, int(V.rows()));
  // The patches first, for the components; the seams' errors count once the mesh is one.
  Report seam_report;
  seam_report.max_errors = options.max_errors;
  const Seams seams = collect_seams(t, S, seam_report);
  int num_patches = 0;
  const std::vector<int> label = face_components(t, int(F.rows()), num_patches, seams.on_seam);
  check_components(t, seams, label, num_patches, report);
  if (!report.ok()) return result;
  LayoutGraph& g = result.graph;
  g.reoriented = inward;

  report.merge(seam_report);
  check_seam_valence(seams, report);
  std::vector<int> node_of(V.rows(), -1);
  for (int v = 0; v < V.rows(); ++v)
    if (seams.degree[v] == 3) node_of[v] = int(g.nodes.size()), g.nodes.push_back(v);
  if (!report.ok()) return result;  // chains need valences 2 and 3 only

  g.face_patch = Eigen::Map<const Eigen::VectorXi>(label.data(), Eigen::Index(label.size()));
  g.patches.resize(num_patches);
  for (int f = 0; f < F.rows(); ++f) g.patches[label[f]].faces.push_back(f);

  trace_arcs(t, seams, g, node_of, report);
  assign_arc_sides(t, g);
  check_arc_sides(g, report);
  if (!report.ok()) return result;
  build_loops(g);
  // Reversing a triangle negates its area vector exactly, and so the sums.
  RowMatrixX3d normals = patch_mean_normals(g, area_vectors);
  if (g.reoriented) normals = -normals;
  order_loops(V, normals, g);
  for (const Patch& p : g.patches) g.inner_loops += int(p.loops.size()) - 1;
  const long chi = long(V.rows() - g.unreferenced.size()) - long(F.rows()) * 3 / 2 + long(F.rows());
  g.genus = int((2 - chi) / 2);

  check_graph(g, report);
  check_patch_topology(t, seams, g, report);
  return result;
}

}  // namespace polycube
