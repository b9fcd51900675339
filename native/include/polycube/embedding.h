// Embedding: the optimal non-degenerate polycube in the shape space (paper Sec. 5). Per axis a
// small QP in patch offsets whose constraints are all difference constraints
// offset[i] - offset[j] >= c; a global similarity fit makes it independent of the mesh's pose.
#pragma once

#include "polycube/polycube.h"
#include "polycube/shape_space.h"

#include <Eigen/Geometry>
#include <optional>

namespace polycube {

// world = scale * rotation * local + translation. Local axes are the polycube's axes.
struct Frame {
  Eigen::Matrix3d rotation = Eigen::Matrix3d::Identity();
  double scale = 1.0;
  Eigen::Vector3d translation = Eigen::Vector3d::Zero();

  RowMatrixX3d to_local(const RowMatrixX3d& world) const;  // #V by 3 -> #V by 3
  RowMatrixX3d to_world(const RowMatrixX3d& local) const;
  // to_world as a homogeneous 4 by 4 matrix on column vectors: [scale rotation | translation].
  Eigen::Matrix4d matrix() const;
  // The frame of the world times 2^exponent (exact): scale and translation times 2^exponent.
  Frame scaled(int exponent) const;
};

// offset[i] - offset[j] >= lower, for two patches i, j of the same normal axis.
struct Difference {
  int i = -1, j = -1;
  double lower = 0.0;
};

// Prescribed signed arc length in local units (Sec. 5.1): L = k*l for a scale k of the current
// length l, or L = -l for a flip. The caller turns "x k" / "flip" into the absolute target.
struct ArcLength {
  int arc = -1;
  double length = 0.0;
};

struct EmbeddingOptions {
  enum class Energy {
    PatchPlanes,    // default: area-weighted least-squares plane of each patch's triangles
    NodePositions,  // the paper's Eq. 12: node positions to their mesh vertices
  };
  Energy energy = Energy::PatchPlanes;
  double min_length = 0.01;      // epsilon: smallest |L| and face separation, local units
                                 // (local = world / bbox diagonal, so 1% of the diagonal)
  // Features of the mesh smaller than min_length keep their size instead of growing to it.
  // An arc is a feature when its mesh path runs straight along its axis: its length on the
  // mesh exceeds its extent e along the axis by at most feature_tolerance of that length (a
  // nearly level arc of a curved mesh, e ~ 0, is not). Its minimum |L| is then
  // clamp(feature_fraction * e, min_length_floor, min_length). A patch is a feature when its
  // triangles lie within feature_tolerance * d of its plane (RMS), d its plane's distance to
  // the nearest other plane of its axis on the mesh (beyond min_length_floor); its faces are
  // kept clamp(feature_fraction * d, ...) from coplanar faces (the pair takes the smaller of
  // its two). Everything else keeps min_length: on a curved mesh nothing changes. An exact
  // polycube is then reproduced exactly down to features of about min_length_floor.
  double min_length_floor = 1e-6;
  double feature_fraction = 0.5;
  double feature_tolerance = 1e-4;
  // Each arc at least this fraction of its length along the mesh (local units, so relative to
  // the bbox diagonal), but not more than its ends' distance along its axis there, where the
  // constraints allow: a floor in a contradicting cycle or in the way of a separation drops to
  // min_length. A long curved arc squeezed to min_length leaves a patch the map must crush
  // (man: mean Dirichlet 48.8 -> 24.3 at 0.3). 0: min_length only.
  double length_floor = 0.3;
  bool fit_rotation = true;      // false: the polycube axes are the mesh's axes
  bool try_permutations = true;  // choose among the six colour permutations
  int max_rounds = 16;           // separation re-solves before giving up
  // Each arc keeps the direction it has on the mesh. Where those contradict around a cycle, the
  // arc of the cycle whose ends are most nearly level on the mesh turns around, if they are
  // level within this (local units; 0: never), each arc at most once.
  double sign_tolerance = 0.02;
  std::vector<ArcLength> lengths;        // prescribed lengths / flips, always honoured
  std::vector<Difference> separations;   // user's "keep apart", always honoured
  // "Make valid": fit to these #P offsets (local units) instead of the mesh, same constraints.
  std::optional<Eigen::VectorXd> target_offsets;
  // Fixed frame (e.g. from an earlier solve, so sliders and constraints keep their meaning).
  std::optional<Frame> frame;
  std::optional<std::array<int, 3>> permutation;
};

struct Embedding {
  std::array<int, 3> permutation{0, 1, 2};  // applied to the input coloring
  Coloring coloring;                         // the permuted coloring actually used
  ShapeSpace space;                          // built from `coloring`
  Frame frame;
  Eigen::VectorXd offsets;  // #P optimal offsets, local units
  Eigen::VectorXd targets;  // #P unconstrained per-patch fits (what the energy pulls toward)
  Eigen::VectorXd weights;  // #P energy weights
  // The fitting energy in local units: area-weighted squared distances of the triangles
  // (centroids) to their polycube planes, or for NodePositions the squared node distances along
  // the normal axes. It equals the best planes' own residual + sum_p w_p (o_p - t_p)^2; with
  // target_offsets only the second term.
  double energy = 0.0;
  // Its per-arc and per-patch minimums (EmbeddingOptions::min_length_floor): check it with these.
  ValidityOptions validity;
  std::vector<Difference> separations_added;  // by the degeneracy loop
  std::vector<int> arcs_turned;                // against their mesh direction (sign_tolerance)
  int rounds = 0;                              // QP solves done
  double qp_ms = 0;                            // time in the per-axis QPs, all rounds
};

struct EmbeddingResult {
  Embedding embedding;
  Report report;  // InfeasibleConstraints / SelfIntersection / ZeroLengthArc when it fails
  // check_validity(graph, embedding.space, embedding.offsets, embedding.validity), from the last
  // round, so that nobody checks it again; left empty when it fails before (InvalidArgument,
  // ForcedZeroArc, InfeasibleConstraints).
  Validity validity;
};

// graph, coloring from the earlier stages; V #V by 3, F #F by 3 the mesh in world units.
EmbeddingResult embed(const LayoutGraph& graph, const Coloring& coloring, const RowMatrixX3d& V,
                      const RowMatrixX3i& F, const EmbeddingOptions& options = {});

// Least-squares similarity aligning the patches' mean normals to their axes (alternating signs
// and orthogonal Procrustes), plus the mesh centroid and bbox diagonal as translation and scale.
Frame fit_frame(const LayoutGraph& graph, const Coloring& coloring, const RowMatrixX3d& V,
                const RowMatrixX3i& F);

}  // namespace polycube
