// Frame fitting: the similarity (rotation, scale, translation) that places the polycube on the
// mesh, its rotation aligning the patches' mean normals with their axes. Internal to Embedding
// (it reads LayoutGraph), beside the stage, which makes its Frame of these (fit_frame).
#pragma once

#include "polycube/layout_graph.h"

#include <utility>
#include <vector>

namespace polycube::detail {

// What the frame needs from the mesh, from one pass over its triangles.
struct MeshSummary {
  RowMatrixX3d normals;      // #P area-weighted mean unit normals
  Eigen::VectorXd area;      // #P patch areas
  Eigen::Vector3d centroid;  // area-weighted
};

// V #V by 3, F #F by 3 (outward).
MeshSummary summarize(const LayoutGraph& graph, const RowMatrixX3d& V, const RowMatrixX3i& F);

// The rotation whose columns the patches of each axis face most (normals #P by 3, area #P,
// patch_axis #P), with signs fixed by the graph, not the pose.
Eigen::Matrix3d fit_rotation(const RowMatrixX3d& normals, const Eigen::VectorXd& area,
                             const std::vector<int>& patch_axis);

// The scale of the frame of rotation R about `centroid` (the area-weighted one, its
// translation): the bbox diagonal of the triangles' vertices (V #V by 3 but `loose`,
// LayoutGraph::unreferenced) in the rotated frame, so that it follows the mesh when it moves.
double frame_scale(const RowMatrixX3d& V, const std::vector<int>& loose, const Eigen::Vector3d& centroid,
                   const Eigen::Matrix3d& R);

// Among `rotations` (one per colour permutation) and the half turns about their axes (both
// leave the energy unchanged once the frame is refitted), the one closest to the mesh's own
// axes: its index and the rotation with that half turn.
std::pair<size_t, Eigen::Matrix3d> closest_to_identity(const std::vector<Eigen::Matrix3d>& rotations);

}  // namespace polycube::detail
