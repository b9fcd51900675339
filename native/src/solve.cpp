#include "polycube/solve.h"

#include "detail/stage_timer.h"
#include "detail/unit_scale.h"
#include "scaled_solution.h"

namespace polycube {

namespace {

// Degeneracy left after the separation rounds is reported through `validity`, not as a
// failure: sliders and "Make valid" start from such results.
bool is_fatal(const Report& report) {
  for (const Error& e : report.errors)
    if (e.code != ErrorCode::SelfIntersection && e.code != ErrorCode::ZeroLengthArc) return true;
  return false;
}

}  // namespace

Solution solve(const RowMatrixX3d& V, const RowMatrixX3i& F, const RowMatrixX2i& S,
               const SolveOptions& options) {
  if (const int k = detail::unit_exponent(V, F)) {  // at unit scale, returned in the mesh's units
    SolveOptions unit = options;
    if (options.embedding.frame) unit.embedding.frame = options.embedding.frame->scaled(k);
    Solution sol = scaled(solve(detail::scaled(V, k), F, S, unit), -k);
    sol.input = std::make_shared<const SolveInput>(SolveInput{V, F, S, options});
    return sol;
  }
  Solution sol;
  sol.input = std::make_shared<const SolveInput>(SolveInput{V, F, S, options});
  detail::StageTimer timer(sol.time_ms);
  LayoutGraphResult graph = build_layout_graph(V, F, S, options.graph);
  timer.lap("layout_graph");
  sol.graph = std::move(graph.graph);
  if (!graph.report.ok()) return sol.report = graph.report, sol;

  ColoringResult coloring = color_arcs(sol.graph, V, F, options.coloring);
  timer.lap("coloring");
  if (!coloring.report.ok()) return sol.report = coloring.report, sol;

  ShapeSpaceResult space = build_shape_space(sol.graph, coloring.coloring);
  timer.lap("shape_space");
  if (!space.report.ok()) return sol.report = space.report, sol;

  EmbeddingResult emb = embed(sol.graph, coloring.coloring, V, F, options.embedding);
  timer.lap("embedding");
  sol.embedding = std::move(emb.embedding);
  if (is_fatal(emb.report)) return sol.report = emb.report, sol;

  sol.polycube = build_polycube(sol.graph, sol.embedding.space, sol.embedding.offsets);
  timer.lap("polycube");
  sol.validity = std::move(emb.validity);  // the embedding's last check, not done twice
  timer.lap("validity");
  return sol;
}

Report check_solved(const Solution& solution) {
  Report r;
  if (!solution.input)
    r.add({ErrorCode::InvalidArgument, "the solution is not from solve(): it holds no mesh", {}, {}, {}, {}, {}});
  else if (!solution.ok())
    r = solution.report;
  else if (!solution.validity.valid)
    r = solution.validity.report;
  return r;
}

}  // namespace polycube
