// The whole of items 1-5 in one call: graph, coloring, shape space, embedding, polycube.
#pragma once

#include "polycube/embedding.h"
#include "polycube/layout_graph.h"
#include "polycube/polycube.h"

#include <map>
#include <string>

namespace polycube {

struct SolveOptions {
  LayoutGraphOptions graph;
  ColoringOptions coloring;
  EmbeddingOptions embedding;
};

struct Solution {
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

}  // namespace polycube
