#include "polycube/tet_mesh.h"

#include "detail/require.h"
#include "detail/untangle.h"

#define TETLIBRARY
#include <tetgen.h>

#include <algorithm>
#include <array>
#include <set>
#include <cmath>
#include <cstdio>
#include <string>
#include <unordered_set>

namespace polycube {

namespace {

using Tet = std::array<int, 4>;

// ============================================================================================
// TetGen
// ============================================================================================

// p: the surface is a PLC; Y: no Steiner points on it; z: 0-based; Q: quiet.
std::string switches(const TetMeshOptions& o, double max_volume) {
  char buf[96];
  std::snprintf(buf, sizeof buf, "pYzQq%.6ga%.9g", o.radius_edge, max_volume);
  return buf;
}

double mean_edge(const RowMatrixX3d& V, const RowMatrixX3i& F) {
  double sum = 0;
  for (int f = 0; f < F.rows(); ++f)
    for (int i = 0; i < 3; ++i) sum += (V.row(F(f, i)) - V.row(F(f, (i + 1) % 3))).norm();
  return sum / (3.0 * F.rows());
}

void run_tetgen(const RowMatrixX3d& V, const RowMatrixX3i& F, const std::string& sw,
                std::vector<Eigen::Vector3d>& points, std::vector<Tet>& tets) {
  tetgenio in, out;
  in.firstnumber = 0;
  in.numberofpoints = int(V.rows());
  in.pointlist = new REAL[3 * V.rows()];
  std::copy(V.data(), V.data() + V.size(), in.pointlist);  // row-major: x y z per point
  in.numberoffacets = int(F.rows());
  in.facetlist = new tetgenio::facet[F.rows()];
  for (int f = 0; f < F.rows(); ++f) {
    tetgenio::facet& facet = in.facetlist[f];
    facet.numberofpolygons = 1;
    facet.polygonlist = new tetgenio::polygon[1];
    facet.numberofholes = 0;
    facet.holelist = nullptr;
    facet.polygonlist[0].numberofvertices = 3;
    facet.polygonlist[0].vertexlist = new int[3]{F(f, 0), F(f, 1), F(f, 2)};
  }
  tetgenbehavior b;
  std::vector<char> arg(sw.begin(), sw.end());
  arg.push_back('\0');
  POLYCUBE_REQUIRE(b.parse_commandline(arg.data()), "TetGen rejected its switches");
  tetrahedralize(&b, &in, &out);
  POLYCUBE_REQUIRE(out.numberofcorners == 4, "TetGen made higher-order tetrahedra");
  points.resize(out.numberofpoints);
  for (int i = 0; i < out.numberofpoints; ++i)
    points[i] = Eigen::Vector3d(out.pointlist[3 * i], out.pointlist[3 * i + 1], out.pointlist[3 * i + 2]);
  tets.resize(out.numberoftetrahedra);
  for (int t = 0; t < out.numberoftetrahedra; ++t)
    for (int k = 0; k < 4; ++k) tets[t][k] = out.tetrahedronlist[4 * t + k];
}

// ============================================================================================
// Splitting simplices that have only surface vertices
// ============================================================================================

std::uint64_t edge_key(int a, int b) {
  return (std::uint64_t(std::min(a, b)) << 32) | std::uint32_t(std::max(a, b));
}

struct Surface {
  std::unordered_set<std::uint64_t> edges;
  std::set<std::array<int, 3>> faces;  // sorted ids
};

std::array<int, 3> sorted(int a, int b, int c) {
  std::array<int, 3> k{a, b, c};
  std::sort(k.begin(), k.end());
  return k;
}

// One pass: the interior edges with both ends on the surface, a set of them sharing no
// tetrahedron, each bisected (its tetrahedra halved). Returns how many were split.
int split_edges_pass(int boundary, const Surface& surface, std::vector<Eigen::Vector3d>& points,
                     std::vector<Tet>& tets) {
  std::vector<std::pair<std::uint64_t, int>> edge_tets;
  for (int t = 0; t < int(tets.size()); ++t)
    for (int i = 0; i < 4; ++i)
      for (int j = i + 1; j < 4; ++j)
        if (tets[t][i] < boundary && tets[t][j] < boundary) {
          const std::uint64_t key = edge_key(tets[t][i], tets[t][j]);
          if (!surface.edges.count(key)) edge_tets.emplace_back(key, t);
        }
  std::sort(edge_tets.begin(), edge_tets.end());
  std::vector<char> taken(tets.size(), 0);
  int split = 0;
  for (size_t k = 0; k < edge_tets.size();) {
    size_t end = k;
    bool free = true;
    for (; end < edge_tets.size() && edge_tets[end].first == edge_tets[k].first; ++end) free = free && !taken[edge_tets[end].second];
    if (free) {
      const int a = int(edge_tets[k].first >> 32), b = int(edge_tets[k].first & 0xffffffffu);
      const int m = int(points.size());
      points.push_back(0.5 * (points[a] + points[b]));
      for (size_t e = k; e < end; ++e) {
        const int t = edge_tets[e].second;
        taken[t] = 1;
        Tet other = tets[t];
        std::replace(tets[t].begin(), tets[t].end(), b, m);  // replacing one end keeps the orientation
        std::replace(other.begin(), other.end(), a, m);
        tets.push_back(other);
      }
      ++split;
    }
    k = end;
  }
  return split;
}

// The same for interior faces with three surface vertices: each split at its centroid (its two
// tetrahedra into three each).
int split_faces_pass(int boundary, const Surface& surface, std::vector<Eigen::Vector3d>& points,
                     std::vector<Tet>& tets) {
  std::vector<std::pair<std::array<int, 3>, int>> face_tets;
  for (int t = 0; t < int(tets.size()); ++t)
    for (int skip = 0; skip < 4; ++skip) {
      int f[3], n = 0;
      for (int i = 0; i < 4; ++i)
        if (i != skip) f[n++] = tets[t][i];
      if (f[0] < boundary && f[1] < boundary && f[2] < boundary) {
        const auto key = sorted(f[0], f[1], f[2]);
        if (!surface.faces.count(key)) face_tets.emplace_back(key, t);
      }
    }
  std::sort(face_tets.begin(), face_tets.end());
  std::vector<char> taken(tets.size(), 0);
  int split = 0;
  for (size_t k = 0; k < face_tets.size();) {
    size_t end = k;
    bool free = true;
    for (; end < face_tets.size() && face_tets[end].first == face_tets[k].first; ++end) free = free && !taken[face_tets[end].second];
    if (free) {
      const std::array<int, 3> f = face_tets[k].first;
      const int m = int(points.size());
      points.push_back((points[f[0]] + points[f[1]] + points[f[2]]) / 3.0);
      for (size_t e = k; e < end; ++e) {
        const int t = face_tets[e].second;
        taken[t] = 1;
        const Tet old = tets[t];
        bool first = true;
        for (int i = 0; i < 4; ++i) {
          if (std::find(f.begin(), f.end(), old[i]) == f.end()) continue;
          Tet child = old;
          child[i] = m;
          if (first) tets[t] = child, first = false;
          else tets.push_back(child);
        }
      }
      ++split;
    }
    k = end;
  }
  return split;
}

// TetGen's Y keeps the surface: its boundary faces are exactly F.
void check_boundary(const std::vector<Tet>& tets, const Surface& surface) {
  std::vector<std::array<int, 3>> faces;
  for (const Tet& t : tets)
    for (int skip = 0; skip < 4; ++skip) {
      int f[3], n = 0;
      for (int i = 0; i < 4; ++i)
        if (i != skip) f[n++] = t[i];
      faces.push_back(sorted(f[0], f[1], f[2]));
    }
  std::sort(faces.begin(), faces.end());
  std::vector<std::array<int, 3>> once;
  for (size_t k = 0; k < faces.size();) {
    size_t end = k;
    while (end < faces.size() && faces[end] == faces[k]) ++end;
    if (end - k == 1) once.push_back(faces[k]);
    k = end;
  }
  POLYCUBE_REQUIRE(once.size() == surface.faces.size() &&
                       std::equal(once.begin(), once.end(), surface.faces.begin()),
                   "TetGen's boundary is not the input surface");
}

}  // namespace

TetMeshResult tetrahedralize(const RowMatrixX3d& V, const RowMatrixX3i& F, const TetMeshOptions& options) {
  TetMeshResult result;
  if (!(options.radius_edge >= 1.0) || !(options.max_volume >= 0) || F.rows() < 4) {
    result.report.add({ErrorCode::InvalidArgument, "radius_edge must be >= 1, max_volume >= 0 and the surface closed", {}, {}, {}, {}, {}});
    return result;
  }
  const double max_volume =
      options.max_volume > 0 ? options.max_volume : std::pow(mean_edge(V, F), 3) / (6 * std::sqrt(2.0));
  std::vector<Eigen::Vector3d> points;
  std::vector<Tet> tets;
  try {
    run_tetgen(V, F, switches(options, max_volume), points, tets);
  } catch (int code) {  // TetGen's error codes: 1 memory, 2 internal, 3 self-intersection, ...
    result.report.add({ErrorCode::InvalidArgument, "TetGen failed with code " + std::to_string(code) +
                       " (3: the surface intersects itself)", {}, {}, {}, {}, {}});
    return result;
  }
  const int boundary = int(V.rows());
  POLYCUBE_REQUIRE(int(points.size()) >= boundary, "TetGen dropped surface vertices");
  for (int v = 0; v < boundary; ++v)
    POLYCUBE_REQUIRE(points[v] == V.row(v).transpose(), "TetGen moved or reordered surface vertices");
  for (Tet& t : tets)
    if (detail::tet_volume(points[t[0]], points[t[1]], points[t[2]], points[t[3]]) < 0) std::swap(t[0], t[1]);

  Surface surface;
  for (int f = 0; f < F.rows(); ++f) {
    surface.faces.insert(sorted(F(f, 0), F(f, 1), F(f, 2)));
    for (int i = 0; i < 3; ++i) surface.edges.insert(edge_key(F(f, i), F(f, (i + 1) % 3)));
  }
  check_boundary(tets, surface);
  TetMesh& mesh = result.mesh;
  if (options.split_surface_simplices) {
    while (int n = split_edges_pass(boundary, surface, points, tets)) mesh.split_edges += n;
    while (int n = split_faces_pass(boundary, surface, points, tets)) mesh.split_faces += n;
  }
  mesh.boundary = boundary;
  mesh.V.resize(points.size(), 3);
  for (size_t v = 0; v < points.size(); ++v) mesh.V.row(v) = points[v].transpose();
  mesh.T.resize(tets.size(), 4);
  for (size_t t = 0; t < tets.size(); ++t)
    for (int k = 0; k < 4; ++k) mesh.T(t, k) = tets[t][k];
  return result;
}

}  // namespace polycube
