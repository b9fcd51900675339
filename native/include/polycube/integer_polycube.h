// IntegerPolycube: the polycube on a grid of cell size h, the domain of the quad layout (paper
// Sec. 6.2). Offsets are scaled by 1/h and made integers that satisfy, exactly, the same
// difference constraints the embedding used: every arc keeps its sign and at least one cell,
// prescribed lengths rounded to whole cells, separations (the user's and the degeneracy loop's).
#pragma once

#include "polycube/solve.h"

namespace polycube {

struct IntegerPolycubeOptions {
  double size = 0.05;  // h, cell size in local units (local = world / bbox diagonal), at most 1
  int cells = 0;       // > 0: choose h so that the surface has about this many unit cells
  int max_rounds = 8;  // validity repairs (order-keeping constraints added) before giving up
  // Refused before any grid is built when the surface would get more cells (area / h^2): a
  // tiny h would otherwise take all memory or hours.
  long long max_cells = 4'000'000;
};

struct IntegerPolycube {
  double size = 0;             // h: local units per cell
  Eigen::VectorXi offsets;     // #P integer offsets; local offset = size * offsets
  Eigen::VectorXd fractional;  // #P the solution's offsets / size (what the rounding started from)
  RowMatrixX3i nodes;          // #N by 3 integer corner positions
  Eigen::VectorXi arc_cells;   // #A signed arc lengths in cells, |.| >= 1
  Polycube polycube;           // build_polycube at size * offsets, local frame
  Validity validity;           // check_validity at size * offsets (min_length size / 2)
  long long cells = 0;         // unit cells on the surface, the coarse quad count
  int moved = 0;               // patches the repair moved off round(fractional)
  int rounds = 0;              // constraint solves done
};

struct IntegerPolycubeResult {
  IntegerPolycube cube;
  // InfeasibleConstraints (patches, arcs of a positive cycle) when the rounded constraints
  // contradict each other; SelfIntersection / ZeroLengthArc when no valid grid polycube was
  // found; InvalidArgument for a bad size or a solution not from solve().
  Report report;
};

// solution  a successful, valid solve(); the lengths and separations kept are those it was
//           solved with (solution.input->options.embedding)
IntegerPolycubeResult integer_polycube(const Solution& solution, const IntegerPolycubeOptions& options = {});

}  // namespace polycube
