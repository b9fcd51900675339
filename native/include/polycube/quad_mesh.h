// Quad meshing from the polycube (paper Sec. 6.2): the unit cells of the integer polycube's
// faces form a conforming coarse quad layout, OpenSubdiv refines it uniformly, and every
// refined vertex is pulled back onto the input through the polycube mesh by barycentric
// coordinates. Irregular vertices sit exactly at the polycube's corners.
#pragma once

#include "polycube/integer_polycube.h"
#include "polycube/parameterization.h"
#include "polycube/progress.h"

#include <map>
#include <string>

namespace polycube {

// A quad mesh on the polycube (local frame) before the pull-back.
struct QuadLayout {
  RowMatrixX3d V;              // #V by 3 positions on the integer polycube, local units
  RowMatrixX4i Q;              // #Q by 4, counter-clockwise seen from outside
  Eigen::VectorXi face_patch;  // #Q polycube face (patch) of each quad
  Eigen::VectorXi node_vertex; // #N vertex at each polycube corner
};

// The unit cells of every face (holes left out), sharing the grid points on the polycube's
// edges: watertight, all quads. V is cube.size times the integer grid points.
QuadLayout quad_layout(const IntegerPolycube& cube);

struct RefineOptions {
  enum class Scheme {
    Bilinear,     // default: points stay on their faces
    CatmullClark  // polycube edges as infinitely sharp creases, points projected onto the faces
  };
  Scheme scheme = Scheme::Bilinear;
  int level = 1;  // uniform levels: 4^level quads per cell
};

// OpenSubdiv Far: TopologyRefiner from the quads, uniform refinement, PrimvarRefiner for the
// positions and the face patches.
QuadLayout refine_layout(const QuadLayout& coarse, const IntegerPolycube& cube,
                         const RefineOptions& options = {});

// The polycube mesh on the integer polycube: `solution` with its offsets and polycube replaced
// by the cube's, parameterized again, so that the grid points are points of it. Shared by
// quad_mesh and hex_mesh.
ParameterizationResult parameterize_on_grid(const Solution& solution, const IntegerPolycube& cube,
                                            const ParameterizationOptions& options = {});

// The vertices of `layout` (on `cube`'s polycube) carried onto `target`, a polycube of the same
// layout graph (the solution's), face by face by the mean value coordinates of the face's loops:
// linear along every edge, so both faces of an edge agree, corners onto corners, and exact where
// the two faces differ by an affine map. quad_mesh's way round a polycube mesh on the integer
// polycube that folds. #V by 3, local frame.
RowMatrixX3d onto_polycube(const QuadLayout& layout, const IntegerPolycube& cube, const Polycube& target);

// Carries each vertex of `layout` (on the polycube of `param`, same frame) to the input mesh:
// located in the triangles of its face by a BVH, interpolated on V_mesh. #V by 3, world units.
RowMatrixX3d pull_back(const QuadLayout& layout, const Parameterization& param);

struct QuadQuality {
  int faces = 0, vertices = 0;
  int irregular = 0;  // vertices of valence != 4 (valence: distinct edge neighbours)
  // Verdict's quad scaled Jacobian: per corner the normalized cross product of its two edges
  // dotted with the quad's unit centre normal, minimum over the corners; min and mean over quads.
  double min_scaled_jacobian = 0, mean_scaled_jacobian = 0;
  int inverted = 0;  // quads with scaled Jacobian <= 0
  // Quads whose shortest edge is under 1 % of the median quad's: collapsed, which the scaled
  // Jacobian (blind to lengths) does not see.
  int crushed = 0;
  // Quads facing away from the reference: Verdict's centre normal against the mean unit normal
  // of the reference's triangles closest to the quad's corners and centre (F_ref's orientation,
  // outward). A quad turned over whole keeps a positive scaled Jacobian (its corners all agree
  // with its own centre normal), so `inverted` misses it; this counts it.
  int turned_over = 0;
  // Quads that fold against the reference: a corner's Jacobian (as Verdict's, over its edges'
  // lengths) taken against the normal of the reference triangle closest to a point just inside
  // the quad from that corner (of equally near ones, the better), <= 0. Sees what the two above
  // miss: a quad bent over a sharp edge of the reference, convex and facing the right way on the
  // whole. Min over all corners.
  int folded = 0;
  double min_surface_jacobian = 0;
  // #faces: per quad the least of its corners by each measure (Verdict's, then the surface's),
  // so that a viewer can show where it is bad: `inverted` and `folded` count those <= 0.
  Eigen::VectorXd scaled_jacobian, surface_jacobian;
  // Two-sided Hausdorff distance between the quads (split into triangles) and the reference,
  // sampled at vertices, edge midpoints and face centres, relative to the reference's bbox
  // diagonal.
  double hausdorff = 0;
  int euler = 0;  // V - E + F
};

// V #V by 3, Q #Q by 4 any quad mesh; V_ref #R by 3, F_ref #T by 3 the surface it approximates.
QuadQuality quad_quality(const RowMatrixX3d& V, const RowMatrixX4i& Q, const RowMatrixX3d& V_ref,
                         const RowMatrixX3i& F_ref);

struct QuadMesh {
  RowMatrixX3d V;               // #V by 3 on the input mesh, world units
  RowMatrixX4i Q;               // #Q by 4, counter-clockwise seen from outside
  Eigen::VectorXi face_patch;   // #Q
  Eigen::VectorXi node_vertex;  // #N vertex at each polycube corner
  RowMatrixX3d V_polycube;      // #V by 3 the grid points they come from, on the integer polycube
                                // (local frame): where the pull-back found them
  int coarse_faces = 0;         // quads before refinement (= cube.cells)
};

// Where the surface map is very anisotropic (at a few polycube corners of proposed layouts) the
// pulled-back quads fold. This pass moves vertices to raise the worst quad's scaled Jacobian,
// locally: only around the quads below `below`, worst first (the max-min step of hex smoothing,
// which never lowers the minimum), then a few smoothing sweeps there. Vertices slide on the
// input: inside a face on its patch, on a polycube edge along the arc (next to a corner of a
// quad being raised, onto either patch: leave_arcs); corners stay. The scaled
// Jacobian is Verdict's, made negative for a quad turned over (its centre normal against the
// input's normals at its corners). No move takes a quad's edge midpoints or centre farther from
// the input than the farthest of them was, nor an input vertex near the quads farther from them
// than that or than it was: the Hausdorff distance stays about what it was.
struct QuadUntangleOptions {
  bool enabled = true;  // off: the vertices stay where the pull-back put them
  // First, where a quad edge inside a face crosses a sharp edge of the input there, which no arc
  // follows (its two sides' normals more than this many degrees apart), the edge's end nearer to
  // it moves onto it, unless that leaves one of the vertex's quads under the worst before, or
  // more than a little (0.02) under `below` and under what it was: a row of quads that straddled
  // the crease gets its edges along it. For CAD parts (45: fandisk at 4,000 quads, 24 under 0.2
  // -> 4, its worst 0.013 -> 0.156; the CAD parts with 5-8 faces at a corner 0.455 -> 0.535).
  // Arc vertices stay: the quad where a crease meets an arc still crosses it. 0 (off) by
  // default: on organic meshes it folded more quads (the CGAL meshes at the default cell size:
  // 36 -> 41-45 at 45, 40 at 60, 43 counting only creases between smooth sides, by Verdict's
  // count; by `folded` about even: 148 -> 140 at 45, 147 at 60, better on some, worse on others).
  double crease_angle = 0;
  double below = 0.3;   // quads under this scaled Jacobian are raised
  int rings = 2;        // rings of quads around them that may move as well
  int rounds = 30;      // worst-first max-min rounds, until one moves nothing
  int sweeps = 5;       // smoothing sweeps over the moving vertices after them
  // Passes of the above at most, each from the quads under `below` after the last, while one
  // raises the minimum scaled Jacobian (rotor: 0.005 after one, 0.187 after three).
  int passes = 3;
  // The arc vertices next to a corner of a quad under `below` may leave the arc for either of
  // its patches: where the input's angle of a patch at a corner exceeds 180 degrees, a quad with
  // two edges along the arcs folds at the corner whatever its other vertices do.
  bool leave_arcs = true;
  // The quads still folded after that (scaled Jacobian <= 0) and this many rings of quads around
  // them are untangled at once, group by group, in the plane of the group's mean input normal,
  // then raised as above once more: a fold of several quads needs several vertices to move
  // together, which single-vertex moves never do (on couplingdown they squeezed such folds into
  // quads collapsed onto a line). The arcs, corners and the groups' borders stay; a group too
  // curved for one plane is left as it is. 0: off.
  int plane_rings = 4;
  Heartbeat heartbeat;  // called before each vertex move and L-BFGS iteration: the stage's cancel
};

// Moves the vertices of `mesh` (pulled back through `param`, whose V_mesh, F and face_patch are
// the surface they slide on) as QuadUntangleOptions says; Q, face_patch, node_vertex and
// V_polycube stay.
void untangle_quads(QuadMesh& mesh, const Parameterization& param, const QuadUntangleOptions& options = {});

struct QuadMeshOptions {
  IntegerPolycubeOptions grid;    // cell size h, or a cell count (see quad_mesh's faces)
  int faces = 0;                  // > 0: target quad count after refinement (overrides grid)
  // Refused before refinement when more quads would come out (coarse cells * 4^level).
  long long max_faces = 16'000'000;
  RefineOptions refine;
  ParameterizationOptions param;  // of the polycube mesh on the integer polycube
  QuadUntangleOptions untangle;   // on by default
  bool measure = true;            // quad_quality at the end (off: QuadMeshResult::quality stays 0)
  // After each stage of time_ms: (stages done, stages), 7 with `measure`, else 6.
  Progress progress;
};

struct QuadMeshResult {
  IntegerPolycube cube;
  QuadMesh mesh;
  QuadQuality quality;
  Report report;  // the integer polycube's or the parameterization's errors
  // The polycube mesh on the integer polycube folded, so the layout went onto the solution's
  // polycube and through the solution's polycube mesh (see quad_mesh).
  bool onto_solution = false;
  // The polycube mesh the quads were pulled back through (on the integer polycube, or the
  // solution's when onto_solution): the surface its vertices slide on.
  Parameterization surface;
  std::map<std::string, double> time_ms;  // integer, param, layout, refine, pull_back, untangle, quality
};

// The whole Sec. 6.2 pipeline after solve(): integer polycube, polycube mesh on it (the mesh
// parameterized again, onto the integer polycube), layout, refinement, pull-back, untangling,
// quality. Where the polycube mesh on the integer polycube keeps folded triangles (rounding made
// a face too different, e.g. a notch of a fifth of a cell a whole cell deep), the layout's points
// go onto the solution's polycube (onto_polycube) and are pulled back through its own polycube
// mesh; the report then stays ok, the quality tells how the quads came out.
// solution  a successful, valid solve(): the mesh and the constraints it was solved with
QuadMeshResult quad_mesh(const Solution& solution, const QuadMeshOptions& options = {});

}  // namespace polycube
