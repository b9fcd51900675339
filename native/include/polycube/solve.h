// The whole of items 1-5 in one call: graph, coloring, shape space, embedding, polycube.
#pragma once

#include "polycube/embedding.h"
#include "polycube/layout_graph.h"
#include "polycube/polycube.h"

#include <map>
#include <memory>
#include <string>

namespace polycube {

struct SolveOptions {
  LayoutGraphOptions graph;
  ColoringOptions coloring;
  EmbeddingOptions embedding;
};

// What solve() was given, as given (F not reoriented): the stages after it read the mesh and the
// constraints from here, so nothing is passed twice.
struct SolveInput {
  RowMatrixX3d V;  // #V by 3
  RowMatrixX3i F;  // #F by 3
  RowMatrixX2i S;  // #S by 2 seam vertex pairs
  SolveOptions options;  // options.embedding: the lengths and separations the integer polycube keeps
};

struct Solution {
  // Shared, so that copies (a polycube moved along the shape space, the integer polycube's) stay
  // cheap. Null in a Solution not from solve(): the stages after it refuse that (InvalidArgument).
  std::shared_ptr<const SolveInput> input;
  LayoutGraph graph;
  Embedding embedding;  // holds the coloring and shape space actually used
  Polycube polycube;    // local frame; embedding.frame maps it onto the mesh
  Validity validity;
  Report report;        // the first failing stage's errors; empty on success
  std::map<std::string, double> time_ms;  // per stage
  bool ok() const { return report.ok(); }
};

// V #V by 3, F #F by 3, S #S by 2 seam vertex pairs. Never throws on bad input: the report
// carries the errors and the stages after the failing one are left empty.
Solution solve(const RowMatrixX3d& V, const RowMatrixX3i& F, const RowMatrixX2i& S,
               const SolveOptions& options = {});

// Why the stages after solve() cannot start from `solution`: InvalidArgument without its input,
// else its errors, else its polycube's defects. Empty when they can.
Report check_solved(const Solution& solution);

}  // namespace polycube
