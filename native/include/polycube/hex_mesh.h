// All-hex meshing from the polycube (paper Sec. 6.3): the integer polycube is cut into its unit
// cells plus a padding layer along the surface (HexGrid). The boundary vertices are the quad
// mesh's, carried onto the input through the polycube mesh; the interior ones follow by a map
// from the cells onto the input's interior: harmonic with the boundary held, untangled where it
// folds (a foldover-free barrier on the hexes' corners), then smoothed without lowering the
// worst hex, boundary vertices sliding on the input (along its arcs on the polycube's edges).
// No tetrahedra: the hexes' own corners are the elements, so the map is as fine as the cells
// whatever the input's triangles.
#pragma once

#include "polycube/quad_mesh.h"

#include <map>
#include <string>
#include <vector>

namespace polycube {

struct HexGridOptions {
  // One layer of hexes between the surface quads and the cell grid shrunk inward by
  // padding_depth cells: no hex then has two faces on the surface, which a curved input would
  // flatten. 0.4 (of the cell next to the surface) shears the padding hexes at concave edges
  // and corners less than 1/3 does and leaves 0.2 to the middle of a one-cell-thick slab.
  bool padding = true;
  double padding_depth = 0.4;
};

// The hex mesh on the polycube, before the pull-back.
struct HexGrid {
  RowMatrixX3d V;     // #V by 3 local frame; rows [0, surface) are the layout's vertices
  RowMatrixX8i H;     // #H by 8: the interior unit cells first, then one hex per surface quad
  int surface = 0;    // vertices on the polycube's surface (the hex mesh's boundary vertices)
  int cells = 0;      // hexes of unit cells: the cells whose centre is inside the polycube
  int padding = 0;    // padding hexes (= the layout's quads when on, else 0)
};

// Cells inside the polycube by scan lines along x: each line through cell centres crosses the
// x-normal faces at the unit cells of the layout, and is inside between pairs.
// layout  quad_layout(cube), the surface quads (the padding hexes' tops)
HexGrid hex_grid(const IntegerPolycube& cube, const QuadLayout& layout, const HexGridOptions& options = {});

struct HexSmoothOptions {
  // Gauss-Seidel sweeps over the vertices: each moves towards the mean of its edge neighbours
  // (full, half or quarter way) or up the gradient of its hexes' corner sum, only where the
  // worst scaled Jacobian of its hexes does not drop and their mean rises: the mesh's minimum
  // never drops. 0 turns the pass off. After 5 the mean hardly rises (pipe: 0.839 after 3,
  // 0.855 after 10) and each sweep costs as much as the first.
  int iterations = 5;
  // Only the vertices of hexes under this scaled Jacobian sweep: the others are near cubes
  // already (most of a CAD part's cells), and moving them gains nothing.
  double sweep_below = 0.9;
  // Then rounds of a local max-min step on the vertices of the hexes below `worst_below`,
  // worst hexes first: up the gradient of a soft minimum of their corners' scaled Jacobians,
  // kept only where the worst of the vertex's hexes rises. 0 turns it off.
  int worst_rounds = 30;
  double worst_below = 0.6;
  // Boundary vertices (given a HexBoundary) slide on the input: inside a polycube face on its
  // patch, on a polycube edge along the arc between its two patches, projected back after each
  // move; corners stay. Off: they stay put.
  bool slide_boundary = true;
  // An arc vertex next to a corner may leave the arc for either of its patches where the input
  // is smooth across it (the patches' normals there less than this many degrees apart): two
  // arcs that leave a corner almost in line (a T-junction of the seams, as on the pipe's bend)
  // bound the scaled Jacobian of the hex at that corner by the sine of their angle. Arcs on
  // sharper edges keep their vertices. 0: every arc vertex stays on its arc.
  double leave_smooth_arcs = 30;
  Heartbeat heartbeat;  // called before each vertex move: the stage's cancel
};

// Where the boundary vertices of a hex mesh may go: the input surface cut into the polycube's
// faces (the polycube mesh's copy of the input, param.V_mesh, param.F, param.face_patch).
struct HexBoundary {
  const RowMatrixX3d* V = nullptr;         // surface vertices, world units
  const RowMatrixX3i* F = nullptr;         // triangles
  const Eigen::VectorXi* face_patch = nullptr;  // patch (polycube face) of each triangle
  // Per boundary vertex (rows [0, surface) of the hex mesh): the patches it lies on, i.e. of
  // its boundary quads. One: slides on that patch; two: along their common arc; more: a corner.
  std::vector<std::vector<int>> patches;
  // The boundary quads (#B by 4 of those rows, outward) and the patch of each (#B). A hex with
  // one of them as a face is judged by its corners and by that quad's corners against the
  // input's normals under them (quad_mesh's measure): sliding then lifts no hex by folding its
  // boundary face over a sharp edge of the input.
  RowMatrixX4i quads;
  Eigen::VectorXi quad_patch;
};

// Moves rows [fixed, #V) of V (#V by 3) of the hexes H as above; with `boundary`, rows
// [0, fixed) slide on it as above (fixed = boundary->patches.size()).
void smooth_hexes(const RowMatrixX8i& H, int fixed, const HexSmoothOptions& options, RowMatrixX3d& V,
                  const HexBoundary* boundary = nullptr);

struct HexQuality {
  int hexes = 0, vertices = 0;
  // Verdict's hex scaled Jacobian: at each of the 8 corners the triple product of its three
  // edges (in the order that is positive for a cube) over their lengths; the minimum over the
  // corners, 0 for a zero-length edge. Min and mean over the hexes; inverted: <= 0.
  double min_scaled_jacobian = 0, mean_scaled_jacobian = 0;
  int inverted = 0;
  // Hexes whose shortest edge is under 1 % of the median hex's: crushed flat, which the scaled
  // Jacobian (blind to lengths) scores as well as a cube.
  int crushed = 0;
  std::vector<int> histogram;  // 20 bins of width 0.1 over [-1, 1] of the scaled Jacobians
  // The boundary: quads in one hex only, outward.
  int boundary_quads = 0;
  int boundary_euler = 0;  // V - E + F of the boundary quads
  int boundary_folded = 0;  // boundary quads folded against the reference, as quad_quality's
  double hausdorff = 0;    // of the boundary quads to the reference, as quad_quality's
  // Per element, so that a viewer can show where it is bad: #hexes the scaled Jacobian of each;
  // the boundary quads (#boundary_quads by 4, boundary_quads(H)) and per quad its
  // QuadQuality::surface_jacobian (boundary_folded counts those <= 0).
  Eigen::VectorXd scaled_jacobian;
  RowMatrixX4i boundary;
  Eigen::VectorXd boundary_surface_jacobian;
};

double hex_scaled_jacobian(const RowMatrixX3d& V, const Eigen::Matrix<int, 1, 8>& hex);

// Every face of the hexes once, for display: a face two hexes share is kept as the first sees it.
struct HexFaces {
  RowMatrixX4i quads;  // #Q by 4, counter-clockwise seen from outside hexes(q, 0)
  RowMatrixX2i hexes;  // #Q by 2: the first hex with the face, the other (-1 on the boundary)
};

// H #H by 8 (VTK order); the faces in order of first appearance. Throws std::invalid_argument
// for a face of more than two hexes.
HexFaces hex_faces(const RowMatrixX8i& H);

// H's faces that belong to one hex only, counter-clockwise seen from outside. #B by 4.
RowMatrixX4i boundary_quads(const RowMatrixX8i& H);

// V #V by 3, H #H by 8 any hex mesh; V_ref #R by 3, F_ref #T by 3 the surface it fills.
HexQuality hex_quality(const RowMatrixX3d& V, const RowMatrixX8i& H, const RowMatrixX3d& V_ref,
                       const RowMatrixX3i& F_ref);

// The untangler's settings for hexes: the surface map's barrier with a few L-BFGS iterations per
// epsilon, which in 3D untangles as well as many and several times sooner (fandisk at 2,000
// cells: 200 -> 20 iterations, 42 -> 5 s); a first epsilon of a fifth of the worst det J, as
// Garanzha et al.'s code starts (fandisk at 4,000 cells: 26 -> 17 s); and an attempt that stops
// raising the worst corner, or undoing folds, gives way to a larger region (a boundary that
// leaves no room held the cow for 110 s; where it does, the worst corner still creeps up for 100
// updates: couplingdown's second attempt took 45 s and undid none).
inline UntangleOptions hex_untangle_defaults() {
  UntangleOptions u;
  u.max_inner = 20;
  u.stall = 10;
  u.eps_scale = 0.2;
  return u;
}

struct HexMeshOptions {
  IntegerPolycubeOptions grid;    // cell size h (local units), or about `cells` surface cells
  // A grid that could hold more hexes is refused before any is built: its surface cells are
  // capped at those of a cube of max_hexes cells (6 max_hexes^(2/3)): by Loomis-Whitney no
  // polycube of that surface encloses more cells.
  long long max_hexes = 8'000'000;
  HexGridOptions layout;
  ParameterizationOptions param;  // of the polycube mesh on the integer polycube
  // The boundary quads, as quad_mesh untangles its quads. Leave crease_angle 0: the hexes under
  // quads snapped onto creases pay for it once the smoothing slides them (rotor at 4,000 cells:
  // worst boundary face -0.030 -> -0.954; fandisk's hexes 0.121 -> 0.079).
  QuadUntangleOptions surface;
  // The hexes a harmonic start inverts are untangled: the foldover-free barrier on the 8 corner
  // tetrahedra of each hex (Garanzha et al. 2021), the boundary held, each hex's reference a
  // cube (a box padding_depth deep for a padding hex).
  UntangleOptions untangle = hex_untangle_defaults();
  HexSmoothOptions smooth;
  // After each stage of time_ms and of the surface's quad_mesh: (stages done, 11).
  Progress progress;
};

struct HexMesh {
  RowMatrixX3d V;           // #V by 3 in the input's interior, world units
  RowMatrixX8i H;           // #H by 8, VTK order, as HexGrid's
  RowMatrixX3d V_polycube;  // #V by 3 the same vertices in the integer polycube, local frame
  int surface = 0, cells = 0, padding = 0;  // as HexGrid's
};

struct HexMeshResult {
  IntegerPolycube cube;
  HexMesh mesh;
  HexQuality quality;  // of the final mesh; its `inverted` counts what untangling left
  // The boundary quads went onto the solution's polycube and through its polycube mesh (see
  // quad_mesh's onto_solution).
  bool onto_solution = false;
  int initial_inverted = 0;  // hexes the harmonic start inverted (a corner <= 0)
  Report report;             // the integer polycube's or the surface map's errors
  // surface (integer polycube, its polycube mesh and the boundary quads), grid, harmonic,
  // untangle, smooth, quality: consecutive, so they add up to the whole.
  std::map<std::string, double> time_ms;
};

// The whole Sec. 6.3 pipeline after solve(): the boundary quads as quad_mesh makes them (integer
// polycube, polycube mesh, pull-back, untangling), the cells of the integer polycube plus a
// padding layer, the interior vertices by a harmonic map from the cells (each a unit cube) with
// the boundary held, untangled where that folds, then smoothed.
// solution  a successful, valid solve(): the mesh and the constraints it was solved with
HexMeshResult hex_mesh(const Solution& solution, const HexMeshOptions& options = {});

}  // namespace polycube
