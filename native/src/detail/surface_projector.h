// Closest points on the input surface for mesh vertices that must stay on it while they move:
// a vertex inside a polycube face slides on its patch's triangles (a BVH per patch), one on a
// polycube edge along the input's arc between its two patches (the mesh edges between them),
// a corner stays. Shared by the hex and the quad smoothing.
#pragma once

#include "detail/triangle_bvh.h"

#include <map>
#include <memory>
#include <utility>
#include <vector>

namespace polycube::detail {

// Per vertex of a quad mesh on the polycube's surface (Q #Q by 4, face_patch #Q its polycube
// face per quad, `vertices` rows): the patches of its quads, sorted. One: inside that face;
// two: on the edge between them; the corners (node_vertex #N, -1 for none) get {-1, -1, -1}.
std::vector<std::vector<int>> vertex_patches(int vertices, const RowMatrixX4i& Q, const Eigen::VectorXi& face_patch,
                                             const Eigen::VectorXi& node_vertex);

// Per vertex (on: its patches, as vertex_patches gives; corner: a mark per vertex): on an arc
// (two patches) and sharing an edge of a quad of Q with a marked vertex.
std::vector<char> arc_vertices_next_to(const RowMatrixX4i& Q, const std::vector<std::vector<int>>& on,
                                       const std::vector<char>& corner);

class SurfaceProjector {
 public:
  // V #V by 3, F #F by 3 the surface (world units), face_patch #F the patch of each triangle;
  // referenced, not copied: they must outlive the projector. patches: per vertex of the moving
  // mesh the patches it lies on (as vertex_patches gives). only: the patches to index, and the
  // arcs between them (all of them when empty). across: per vertex (or empty), whether a vertex
  // on an arc may leave it for either of its two patches rather than slide along it.
  SurfaceProjector(const RowMatrixX3d& V, const RowMatrixX3i& F, const Eigen::VectorXi& face_patch,
                   std::vector<std::vector<int>> patches, const std::vector<int>& only = {},
                   std::vector<char> across = {});

  // Inside an indexed face or on an indexed arc: not a corner.
  bool movable(int v) const;

  // From now on v, on an arc, may leave it for either of its two patches (as `across` says).
  void leave_arc(int v) { across_[v] = 1; }

  // The closest point to x of v's patch, or of its arc (of its two patches when it may leave the
  // arc); v must be movable.
  Eigen::RowVector3d project(int v, const Eigen::RowVector3d& x) const;

  // The unit normal of the triangle of `patch` closest to x (outward when F is); the patch must
  // be indexed.
  Eigen::Vector3d normal(int patch, const Eigen::Vector3d& x) const;
  // The distance from x to the triangles of `patch` (indexed as for normal).
  double distance(int patch, const Eigen::Vector3d& x) const;
  // The input's normal under a corner of a quad of `patch` at vertex v, `probe` a point just
  // inside the quad from the corner: that of the triangle closest to it on `patch`, or on the
  // arc's other patch when v lies on an arc and that one is closer (the quad lies over the arc's
  // other side there, or folds over it).
  Eigen::Vector3d normal_under(int v, int patch, const Eigen::Vector3d& probe) const;

 private:
  const RowMatrixX3d& V_;
  const RowMatrixX3i& F_;
  std::vector<std::vector<int>> patches_;
  std::vector<char> across_;
  std::vector<std::unique_ptr<TriangleBvh>> bvh_;                        // per patch, null if not indexed
  std::map<std::pair<int, int>, std::vector<std::pair<int, int>>> arcs_;  // patch pair -> mesh edges
};

}  // namespace polycube::detail
