// Parameterization: a bijective map of the mesh onto its polycube, the "polycube mesh" (paper
// Sec. 6.1). Nodes go to the polycube's corners, arc vertices onto its edges by arc-length
// ratio, and every patch is mapped onto its face with all of its loops fixed: a Tutte map with
// positive weights (bijective on a rectangle), untangled (Garanzha et al. 2021) where the face
// is not convex or has holes, then relaxed with the same foldover-free energy to lower its
// distortion. Patches are solved in parallel.
#pragma once

#include "polycube/solve.h"

#include <map>
#include <string>

namespace polycube {

struct ParameterizationOptions {
  enum class Weights {
    Cotangent,  // default: cotangent weights of the input mesh, clamped to >= cotangent_floor
    Uniform,    // Tutte's barycentric map
  };
  Weights weights = Weights::Cotangent;
  double cotangent_floor = 1e-2;   // keeps every weight positive, so Floater's theorem applies
  double degenerate_area = 1e-12;  // a triangle with less than this * its face's area is degenerate

  // Foldover-free untangling, run only on patches whose initial map has inverted or degenerate
  // triangles, first on a few rings around them.
  UntangleOptions untangle;
  // Then, on every patch whose map is foldover-free, the same barrier energy minimized over all
  // interior vertices, boundary fixed, from that map (so it stays foldover-free): Tutte squeezes
  // the interior wherever the face's outline differs from the patch's (triangles at 1e-6 of
  // their area on organic meshes); this spreads it out.
  RelaxOptions relax;

  struct Uv {
    double margin = 0.004;  // gap around each island, in units of the unit square
  } uv;

  // For a caller that needs only the verdict (propose_layout's map check): once one patch stays
  // folded the map cannot be bijective, so the other patches stop where they are. The report
  // then names that patch alone, and the map is left unfinished: no UVs, figures left at 0.
  bool stop_at_first_fold = false;
};

struct Parameterization {
  // The polycube mesh. Rows [0, #V) are the input's vertices at their input index; split
  // vertices (midpoints of chords and of edges the face leaves no room, see split_vertices)
  // are appended.
  RowMatrixX3d V;               // #V' by 3 positions on the polycube surface, local frame
  RowMatrixX3i F;               // #F' by 3 triangles, counter-clockwise seen from outside
  Eigen::VectorXi face_patch;   // #F' patch (= polycube face) of each triangle
  Eigen::VectorXi parent_face;  // #F' input triangle each one comes from
  RowMatrixX3d V_mesh;          // #V' by 3 the same vertices on the input mesh (world units)
  // Per-corner UVs of the "Polycube" UV map: corner i of triangle f is row 3f + i (Blender's
  // loop order). One axis-aligned island per face, one texel scale for all, packed in [0,1]^2.
  Eigen::MatrixXd uv;           // 3#F' by 2

  int inverted = 0;        // triangles with negative area seen from outside their face; 0 on success
  int degenerate = 0;      // triangles below degenerate_area * face area; 0 on success
  int split_vertices = 0;  // #V' - #V
  Eigen::VectorXi initial_folds;  // #P inverted + degenerate triangles of each initial Tutte map
  int untangled_patches = 0;      // patches that needed untangling
  // Distortion after scaling the polycube to the mesh's total area, area-weighted over the
  // input mesh: symmetric Dirichlet |J|^2 + |J^-1|^2 (4 for an isometry) and the area ratio
  // max(a'/a, a/a') (1 where area is kept).
  double dirichlet_mean = 0, dirichlet_max = 0;
  double area_ratio_mean = 0, area_ratio_max = 0;
};

struct ParameterizationResult {
  Parameterization param;
  // InvalidArgument for a solution not from solve(); the solution's errors, or an invalid
  // polycube's (SelfIntersection, ZeroLengthArc); or
  // SelfIntersection per patch left with folded triangles (with the patch and its triangles).
  Report report;
  std::map<std::string, double> time_ms;  // per step: split, boundary, patches, uv, quality
};

// solution  a successful solve() whose polycube is valid; the mesh is the one it was solved from
// (solution.input: V #V by 3 world units, F #F by 3)
ParameterizationResult parameterize(const Solution& solution, const ParameterizationOptions& options = {});

}  // namespace polycube
