// Plain array types and the structured error report shared by every stage.
#pragma once

#include "polycube/progress.h"

#include <Eigen/Core>

#include <string>
#include <utility>
#include <vector>

namespace polycube {

using RowMatrixX3d = Eigen::Matrix<double, Eigen::Dynamic, 3, Eigen::RowMajor>;
using RowMatrixX3i = Eigen::Matrix<int, Eigen::Dynamic, 3, Eigen::RowMajor>;
using RowMatrixX2i = Eigen::Matrix<int, Eigen::Dynamic, 2, Eigen::RowMajor>;
using RowMatrixX4i = Eigen::Matrix<int, Eigen::Dynamic, 4, Eigen::RowMajor>;
// 8 vertex ids per hex in VTK's order: bottom quad 0-1-2-3 counter-clockwise seen from the top
// quad 4-5-6-7 (k + 4 above k), so that the Jacobian is positive.
using RowMatrixX8i = Eigen::Matrix<int, Eigen::Dynamic, 8, Eigen::RowMajor>;

// The foldover-free barrier of Garanzha et al. 2021 (detail/untangle.h), shared by the stages
// that untangle a map (Parameterization's triangles, QuadMesh's quads, HexMesh's hexes); their
// Options hold these.
struct UntangleOptions {
  double theta = 1.0 / 128.0;      // energy (1 - theta) * shape + theta * area
  int max_outer = 100;             // regularization (epsilon) updates per attempt
  int max_inner = 200;             // L-BFGS iterations per epsilon
  double energy_tolerance = 1e-4;  // stop once foldover-free and the energy changes less
  int rings = 3;                   // first attempt frees this many rings around the folds;
                                   // each failure quadruples it, up to the whole patch
  int stall = 0;                   // an attempt ends once its smallest det J has not risen
                                   // (by 1 %), or no fold has come undone, for this many
                                   // epsilon updates; 0: never
  double eps_scale = 1;            // the first epsilon: this times the most negative det J
  Heartbeat heartbeat;             // called every L-BFGS iteration: the stage's cancel
};

// The same barrier minimized over every free vertex of a foldover-free map.
struct RelaxOptions {
  bool enabled = true;
  // Area weight (shape gets 1 - theta). Tutte's distortion is mostly in area: the untangler's
  // 1/128 leaves much of it, 0.5 removes more but folds more quads pulled back through the map.
  double theta = 0.1;
  int iterations = 1000;    // L-BFGS iterations per patch at most: the bound on its cost
  double tolerance = 1e-6;  // stop once an iteration lowers the energy by less, relatively
  Heartbeat heartbeat;      // called every iteration: the stage's cancel
};

// Machine-readable codes. The string form (error_code_name) is what Python, the CLI JSON
// and Blender see; keep names stable.
enum class ErrorCode {
  EmptyMesh,             // no vertices or no triangles
  IndexOutOfRange,       // a triangle or seam refers to a vertex that does not exist
  NonFiniteCoordinate,   // NaN or inf in V
  CoordinateRange,       // coordinates too large, or an extent too small, for double precision
  DegenerateTriangle,    // zero area, or a repeated vertex
  OpenMesh,              // boundary edges
  NonManifoldEdge,       // an edge in three or more triangles
  NonManifoldVertex,     // a vertex whose triangles form several fans
  InconsistentOrientation,  // two triangles traverse a shared edge the same way
  MultipleComponents,    // more than one connected component
  SeamNotMeshEdge,       // a seam pair that is no edge of the mesh
  BadSeamValence,        // a seam vertex with 1 or >= 4 seam edges
  SeamLoopWithoutNode,   // a closed seam chain with no node on it
  SelfLoopArc,           // an arc from a node back to itself
  SameSideArc,           // an arc with one patch on both sides
  OddPatchValence,       // a patch loop with an odd number of corner nodes (Def. 3.1)
  TooFewPatches,         // fewer than 4 patches
  PatchWithHandle,       // a patch that is not a disk with holes
  ColoringConflict,      // no axis labeling exists (Alg. 1 fails)
  ForcedZeroArc,         // an arc whose two end nodes share their patch of the arc's axis
  InfeasibleConstraints, // sign / length / separation constraints contradict each other
  ZeroLengthArc,         // embedding has an arc of (near) zero length
  SelfIntersection,      // two non-adjacent faces touch or cross
  InvalidArgument,       // a malformed option (unknown arc, wrong array length, ...)
};

const char* error_code_name(ErrorCode code);

// One problem, with the offending elements. Edges are mesh vertex pairs (not indices into an
// edge list), faces are triangle indices of the input F. Graph-level problems also name
// patches and arcs and, for Blender's "Select", the mesh elements they cover.
struct Error {
  ErrorCode code;
  std::string message;  // one line a person understands
  std::vector<int> vertices;
  std::vector<std::pair<int, int>> edges;
  std::vector<int> faces;
  std::vector<int> patches;
  std::vector<int> arcs;
};

// All problems found, capped: the first `max_errors` are kept, `omitted` counts the rest.
struct Report {
  std::vector<Error> errors;
  int omitted = 0;
  int max_errors = 50;

  bool ok() const { return errors.empty() && omitted == 0; }
  void add(Error e);
  void merge(const Report& other);
};

}  // namespace polycube
