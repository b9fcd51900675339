// The Repairer behind repair_labels: a labeling's charts and the rules that relabel them, one
// member function per rule. The topology rules and the rounds are in repair.cpp, the embedding
// feedback (rules that answer solve()'s errors on a valid layout) in embedding_feedback.cpp.
#pragma once

#include "proposal/proposal_internal.h"

#include <atomic>
#include <set>
#include <utility>
#include <vector>

namespace polycube::proposal {

using Labels = std::vector<int>;

struct Repairer {
  const Context& ctx;
  Labels& labels;
  const RepairParams& params;
  RepairResult& result;
  Charts charts;
  std::vector<char> cut_face;       // #F: on a handle cut strip
  std::vector<char> chart_has_cut;  // #C
  int embed_rounds = 0;             // embedding checks so far
  bool merge_cheapest = true;       // degenerate arcs: merge the cheapest chart, or the smallest
  int repeats = 0;                  // rounds that began on labels seen before (the rules cycle)

  void find_charts_now();

  void fire(const char* rule) { ++result.fired[rule]; }

  // Charts across an edge from `faces` (other than the faces' own chart).
  std::set<int> neighbour_charts(const std::vector<int>& faces, int own) const;

  // Data cost of giving `faces` label l, plus a penalty per neighbouring chart of l's axis.
  double relabel_cost(const std::vector<int>& faces, const std::set<int>& nbrs, int l) const;

  int best_label(const std::vector<int>& faces, const std::set<int>& nbrs,
                 const std::vector<int>& candidates) const;

  void relabel(const std::vector<int>& faces, int l);

  // The chart takes the label of one of its neighbours (so it merges with it). With
  // `allow_conflict` false, a chart whose every merge would make charts of one axis touch (a
  // band between opposite charts) stays. Returns whether it changed.
  bool merge_chart(int c, bool allow_conflict = true);

  // ---- small_chart ---------------------------------------------------------------------------
  bool fix_small_charts();

  // ---- opposite_charts -----------------------------------------------------------------------
  bool fix_opposite_charts();

  // ---- corner_split --------------------------------------------------------------------------
  // Problems near the faces: excess boundary valence at their vertices and touching charts of
  // one axis across their edges.
  int local_problems(const std::vector<int>& faces) const;

  // Wedges of the fan at v: maximal runs of faces not separated from each other.
  std::vector<std::vector<int>> wedges(int v) const;

  // Tries every wedge with every other label of the fan; keeps the relabeling that leaves the
  // fewest local problems (then the lowest data cost). Wedges on a handle cut stay.
  void split_corner(int v);

  bool fix_corners();

  // ---- handle_cut ----------------------------------------------------------------------------
  // Tree-cotree on the chart: a breadth-first tree of its faces from one boundary face, and a
  // spanning forest of the remaining interior edges with all boundary vertices as one vertex.
  // An edge left over by both closes a dual loop that is not contractible. The strip cut is the
  // edge's two faces joined to the nearest boundary (so both sides of the strip reach the
  // boundary and get corners); the first strip whose removal leaves the chart connected crosses
  // a handle.
  bool cut_handle(int c);

  // The faces of chart c whose normal fits another label best take their best label, if that
  // lowers the chart's genus and leaves no chart below the minimum area: a handle often joins
  // faces of several normal directions (the outside of a ring and its hole's wall).
  bool split_misfits(int c);

  // The label of least data cost at face f other than `except`.
  int best_data_label(int f, int except) const;

  // Whether chart c without `strip` has a lower genus than c.
  bool lowers_genus(int c, const std::vector<int>& strip) const;

  // Parent of each face of chart c in a breadth-first forest from `seeds` (-1 at seeds).
  std::vector<int> face_tree(int c, const std::vector<int>& seeds) const;

  // Removes `strip` from chart c. The rest must stay connected up to pockets no larger than
  // the strip (faces a zig-zag strip encloses); those join the strip. False if it separates.
  bool absorb_pockets(int c, std::vector<int>& strip) const;

  // ---- corner_free_loop ----------------------------------------------------------------------
  // An island joins the chart around it if that makes no charts of one axis touch. Otherwise
  // one of the two charts wraps around (a tube labeled with one side): the faces of a band along
  // the loop take their best label among the chart's own and the two axes that neither chart
  // has, on the side where that gains most, which puts corners on the loop.
  bool split_corner_free_loop(const Error& e, int a, int b);

  // ---- dangling_seam ---------------------------------------------------------------------------
  // The locked chain from its loose end v (seam valence 1): its vertices up to the first that
  // is no plain chain vertex (another end, or where it meets other boundaries), in order.
  std::vector<int> locked_chain(int v) const;

  // Half-edges of the shortest edge path inside chart c from v to a vertex on a boundary other
  // than the chain's (empty when there is none).
  std::vector<int> path_to_boundary(int v, int c, const std::vector<int>& chain) const;

  // A locked seam that ends inside a chart (a chain the user marked across a face): the chain,
  // extended from each loose end by the shortest edge path to the chart's boundary, cuts the
  // chart in two, and the smaller side takes its best label of another axis, so that the chain
  // becomes a chart boundary. The side is held like a handle cut, so that no merge undoes it.
  bool fix_dangling_seam(int v);

  // The faces of chart c in the smaller (by area) of the parts the `cut` edges leave; empty if
  // the cut leaves the chart in one piece.
  std::vector<int> smaller_side(int c, const std::set<std::pair<int, int>>& cut) const;

  // ---- from the validator's errors -----------------------------------------------------------
  int chart_of_patch(const LayoutGraph& g, int p) const;

  // Charts named by an error: its patches, both sides of its arcs and of its first edge (for a
  // seam's loose ends, the charts round them).
  std::vector<int> charts_of(const Error& e, const LayoutGraph& g) const;

  // Data cost the chart's best merge adds (infinite if it cannot merge).
  double merge_cost(int c) const;

  // The chart of a degenerate arc that merges: charts holding no handle cut first, then the one
  // whose merge costs least data (merging the smallest instead took large charts of another
  // normal direction along: fandisk's dirichlet 9.8e3 -> 6.9), or with !merge_cheapest the
  // smallest; once the rules cycle (a merge undone by a later rule), the next chart in that
  // order at each repeat.
  int degenerate_choice(const std::vector<int>& cs) const;

  // Returns false when no error can be repaired by relabeling (bad mesh, too few charts).
  bool fix_from_report(const Report& report, const LayoutGraph& g);

  // ---- embedding ----------------------------------------------------------------------------
  // Faces of other charts (none holding a handle cut) sharing a vertex with chart c take its
  // label: its arcs get longer. Only small charts grow: a large one named round after round
  // would swallow its neighbours, and their triangles would face away from its label (the cow
  // had 27 % of its area labeled backwards). Returns whether any face changed.
  bool grow_chart(int c);

  // One fix per round, on the smallest chart the errors name (fixes of several errors at once
  // would take away more charts than needed). In the first kGrowRounds rounds the smallest
  // grows by a ring, which lengthens its arcs and keeps the charts (a merged chart spanning
  // several normal directions maps to its face with huge distortion); later, or when it cannot
  // grow, a chart that can merge without making charts of one axis touch merges.
  bool fix_embedding(const Report& report, const LayoutGraph& g);

  // ---- restore_chart --------------------------------------------------------------------------
  // The repairs merge and grow charts until the layout embeds, often more than needed: the
  // problem a merge fixed may be gone after later ones. Each chart of the graph-cut labeling
  // (above the minimum area) whose faces lost its label takes it back if the layout stays valid
  // and still embeds, the charts whose loss costs most data first (a chart spanning several
  // normal directions maps to its face with huge distortion). The graph-cut charts gave rotor
  // and man 8x and 17x lower distortion than those of the first valid layout.
  void restore_charts(const Labels& initial);

  bool cancelled() const { return params.cancel && params.cancel->load(std::memory_order_relaxed); }

  // ---- the rounds ------------------------------------------------------------------------------
  // Topology rounds until the layout is valid; then, while embedding rounds are left, an
  // embedding check whose problems restart the topology rounds. Ends on the last valid layout,
  // with the charts the embedding rounds took away restored where they can be.
  void run();
};

}  // namespace polycube::proposal
