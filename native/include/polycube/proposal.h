// Proposal: an automatic layout graph for a closed mesh (the paper's future work), as seams the
// LayoutGraph stage accepts. Orientation search, graph-cut labeling of triangles with +-X/Y/Z
// (Gregson et al. 2011, PolyCut), local topology repair until the charts form a valid polycube
// graph, and straightened chart boundaries.
#pragma once

#include "polycube/progress.h"
#include "polycube/types.h"

#include <functional>
#include <map>
#include <optional>
#include <string>
#include <vector>

namespace polycube {

struct ProposalOptions {
  // 0..1: more detail means a weaker smoothness term and a smaller minimum chart, hence more
  // (and smaller) charts. 0.5 suits CAD-like and organic models alike.
  double detail = 0.5;

  // Rotation R (aligned = R * mesh) in which the mesh is labeled. Unset: the rotation that
  // makes the area-weighted normals most axis-aligned (maximum of sum a_f |n_f|_4^4).
  std::optional<Eigen::Matrix3d> rotation;

  // #L by 2 vertex pairs that must be chart boundaries of the result (seams the user marked).
  RowMatrixX2i locked_seams;

  struct Labeling {
    double sigma = 0.2;          // width of the normal-deviation data term (Gregson 2011)
    double smoothness = 1.0;     // scale of the boundary-length term (times detail's factor)
    double crease_width = 0.25;  // boundaries across creases cost exp(-(1 - n_f.n_g) / width)
    int max_cycles = 3;          // alpha-expansion cycles over the six labels
  } labeling;

  struct Repair {
    int max_rounds = 200;        // rounds of local relabeling before giving up
    // Charts below this fraction of the total area are merged into a neighbour; the value
    // used is min_chart_area * 4 * (1 - detail)^2 (so 1x at detail 0.5, 0 at detail 1).
    double min_chart_area = 2.5e-4;
    // Once the layout is valid, solve() checks that it embeds as a valid polycube; on
    // infeasible sign constraints or defects the smallest chart involved merges and the
    // topology is repaired again, at most this many times. 0: layout validity only.
    int max_embed_rounds = 40;
  } repair;

  // When no layout goes through and a valid one was found, the mesh's handles in balls below
  // this fraction of the area are named (Proposal::small_handles): a valid layout round a small
  // handle often finds no polycube (elephant's tail and trunk, about 4 % each; filled, it goes
  // through). An invalid layout names those too small for a tunnel's charts instead. 0: none.
  double handle_hint_area = 0.05;
  // When no handle lies within that area, the search doubles it up to this fraction, naming
  // the smallest handles there are (what a fill might let through, not a defect of the scan).
  double max_handle_hint_area = 0.25;

  struct Arcs {
    bool straighten = true;  // replace each arc by the shortest edge path in a corridor
    int corridor_rings = 3;  // corridor: faces within this many vertex rings of the arc
    // A mesh edge on a sharp feature (its two normals more than feature_angle degrees apart)
    // costs feature_cost times its length, so that an arc follows a sharp edge instead of
    // cutting the chord of its curve (a filleted block's bottom rim): quads then meet at the
    // feature rather than straddle it.
    double feature_angle = 60;
    double feature_cost = 0.25;
  } arcs;

  // A layout that does not go through (embed as a valid polycube whose map is bijective) is
  // proposed again at other settings until one does: for k = 0, 1, ... detail +
  // detail_steps[k] (clamped to [0, 1]), then the frame turned by turn_degrees[k] about x, y
  // and z (not when `rotation` is given). Charts of another size or a turned labeling often
  // avoid the contradicting arcs or defects of the first (a knot has no preferred frame). The
  // first that goes through wins (unless stretched, see max_stretch), else the best (embeds
  // over valid over invalid, earliest). Each attempt costs about as much as the first.
  struct Attempts {
    int max_attempts = 21;  // in all, the first included (9 above, 12 below); 1: no retries
    // A layout that goes through with its arcs stretched by more than this (length-weighted
    // mean |ln(polycube / mesh length)|, polycube scaled to the arcs' total) does not end the
    // ladder: later attempts with less stretch are map-checked, and the least stretched that
    // goes through wins. A stretched arc stretches the map of its patches (bull's first layout,
    // 0.50, maps with Dirichlet 19.4; its last, 0.41, with 8.2). Below about 0.35 the stretch
    // no longer ranks maps (man's 0.28 maps worse than its 0.33); the layouts the other CGAL
    // meshes keep stay below 0.33. Where it fires, the rest of the ladder runs (bull: 2.4 s ->
    // 13 s). 0: the first that goes through wins.
    double max_stretch = 0.35;
    std::vector<double> detail_steps = {-0.3, 0.2};
    std::vector<double> turn_degrees = {25.0, -25.0};
    // When none of those goes through but one gave a valid layout, a second ladder: for each of
    // more_details (added to detail), the frame turned by each of more_turns about x, y and z.
    // A valid layout round small handles is that sensitive to detail and frame: elephant goes
    // through only there (detail 0.9, turned by +12 degrees about y; the 8th of these 12).
    std::vector<double> more_details = {0.2, 0.4};
    std::vector<double> more_turns = {12.0, -12.0};
    bool check_map = true;  // parameterize an embedding layout; false: embedding is enough
    // The layouts of later attempts are built ahead, this many at once at most and no more
    // than TBB has threads, while the map checks (parallel inside) run one at a time in order;
    // those not needed once one goes through stop. The proposal, its log and the progress
    // calls are those of one at a time (1), only sooner. The first runs alone: it usually goes
    // through, and others beside it would only slow it. Each layout in flight holds its own
    // labeling state, about 0.5 KB a triangle (500 MB at 1M triangles).
    int parallel = 4;
    // Called after each attempt with the attempts done and the most there can be (a progress
    // display; Blender's cursor counter). Unset: none. One that can cancel is also asked every
    // 0.1 s while an attempt runs (with the attempts done so far): the first may take minutes.
    Progress progress;
  } attempts;
};

// One setting the proposal tried, in order (what a batch run logs to tell why a mesh failed).
struct ProposalAttempt {
  double detail = 0.5;
  Eigen::Matrix3d rotation = Eigen::Matrix3d::Identity();  // aligned = R * mesh
  int charts = 0;
  bool valid = false, embeds = false;
  bool map_checked = false, maps = false;  // a more stretched layout than one that went through
                                           // is not map-checked
  double stretch = 0;  // mean |ln(polycube / mesh length)| of the arcs (infinite unless it
                       // embeds; 0 with Attempts::max_stretch 0)
  double ms = 0;       // this attempt's time, map check included
};

struct Proposal {
  RowMatrixX2i seams;          // #S by 2 vertex pairs, the chart boundaries (includes locked)
  Eigen::VectorXi labels;      // #F in 0..5: 2 * axis + (1 if the normal points to -axis)
  Eigen::VectorXi face_chart;  // #F chart id (connected faces of one label)
  int charts = 0;              // number of charts (patches of the layout graph)
  int corners = 0;             // number of nodes
  Eigen::Matrix3d rotation = Eigen::Matrix3d::Identity();  // the R used: aligned = R * mesh
  std::map<std::string, int> repairs;      // how often each repair rule fired
  // Per step (check, orientation, labeling, repair, arcs, validate, map, handles), summed over
  // the attempts counted: with layouts built in parallel the sum exceeds the wall time.
  std::map<std::string, double> time_ms;
  bool valid = false;  // seams pass build_layout_graph, color_arcs and build_shape_space
  Report report;       // the validator's errors when !valid (or bad input), led by one
                       // patch_with_handle per handle in small_handles
  bool embeds = false;      // valid, and solve() on the seams gives a valid polycube
  Report embedding_report;  // solve()'s errors or defects when valid but !embeds
  bool maps = false;        // embeds, and its parameterization is bijective (if checked)
  Report map_report;        // when embeds but !maps: parameterize()'s first folded patch
  // When the layout does not go through, the mesh's handles that may be why (see
  // handle_hint_area): each one's faces, also named by a patch_with_handle leading `report`
  // (!valid), `embedding_report` (!embeds) or `map_report`. fill_small_handles with max_area
  // fill_area fills exactly these (0 when none is named).
  std::vector<std::vector<int>> small_handles;
  double fill_area = 0;
  int attempts = 0;         // settings tried (see ProposalOptions::Attempts)
  std::vector<ProposalAttempt> attempt_log;  // #attempts: each setting tried and what it gave
  double detail = 0.5;      // the detail of the layout returned
  bool reoriented = false;  // the input's triangles all faced inward: the proposal is of their
                            // reversal (outward_faces)
};

// V  #V by 3 vertex positions
// F  #F by 3 triangle vertex ids of a closed, oriented (outward or all inward), manifold mesh
// Never throws on bad input: a mesh the layout graph stage rejects comes back with its errors.
Proposal propose_layout(const RowMatrixX3d& V, const RowMatrixX3i& F,
                        const ProposalOptions& options = {});

struct FillHandlesOptions {
  // Handles that fit in a ball of whole vertex rings below this fraction of the total area are
  // filled: the size below which propose_layout, at the default detail, names a handle too
  // small for the charts of a polycube tunnel (a defect of the scan, not a feature).
  double max_area = 2e-3;
  // (0, n) once the n small handles are found, then (k, n) after the k-th is cut.
  Progress progress;
};

struct FilledMesh {
  RowMatrixX3d V;              // #V' by 3: the kept vertices in their order, then the caps'
  RowMatrixX3i F;              // #F' by 3
  Eigen::VectorXi old_vertex;  // #V': the input id of each vertex, -1 for a cap's centre
  int filled = 0;              // handles removed (the genus drops by as many)
  Report report;               // the input's errors when it is no closed manifold mesh
};

// Mesh clean-up the user asks for; propose_layout never changes the mesh. Each small handle is
// cut along the shortest non-contractible loop of triangles within its ball (through the hole
// or round the bridge, whichever is shorter) and both sides are capped by a fan round their
// centre. A handle whose cut would pinch the mesh stays. Unchanged input when none is filled.
// V  #V by 3,  F  #F by 3 (closed, oriented, manifold)
FilledMesh fill_small_handles(const RowMatrixX3d& V, const RowMatrixX3i& F,
                              const FillHandlesOptions& options = {});

// The input's vertex pairs `edges` (#E by 2, e.g. its seams) that are still edges of the filled
// mesh, in its vertex ids: #E' by 2, in their order.
RowMatrixX2i kept_edges(const FilledMesh& filled, const RowMatrixX2i& edges);

// 2 * axis + (sign < 0): the label whose direction is the unit vector sign * e_axis.
inline Eigen::Vector3d label_direction(int label) {
  Eigen::Vector3d d = Eigen::Vector3d::Zero();
  d[label / 2] = label % 2 ? -1.0 : 1.0;
  return d;
}

}  // namespace polycube
