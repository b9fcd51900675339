// Vertex moves that never lower the worst element around the moved vertex, for hex and quad
// meshes: smoothing sweeps (towards the neighbours' mean, or up the sum of the corner
// qualities) kept only where the local minimum stays and the local mean rises, and local
// max-min steps (up a soft minimum of the corners) kept only where the local minimum rises;
// both only where the elements still fit (ElementQuality::fits) and no corner turns
// non-positive. Vertices on the surface slide on it through a SurfaceProjector.
#pragma once

#include "detail/surface_projector.h"

#include <utility>
#include <vector>

namespace polycube::detail {

using RowMatrixXi = Eigen::Matrix<int, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

// The scaled Jacobian does not see lengths, so a max-min step may shorten an edge without end:
// the quads' and the hexes' ElementQuality::fits refuse a move that takes an element's shortest
// edge under this share of what it was when their smoothing began.
constexpr double kMinEdgeShare = 0.1;

// The quality of the elements being smoothed, read from the positions the smoother moves, in
// [-1, 1] (a scaled Jacobian): per corner, and per element their minimum. Called concurrently.
class ElementQuality {
 public:
  virtual ~ElementQuality() = default;
  double element(int e) const;  // the least of e's corners
  virtual void corners(int e, std::vector<double>& out) const = 0;  // appends e's corners
  // Whether v's `elements` may be where a trial move of v put them (closer to a surface than a
  // bound, say); a move they do not fit is refused whatever its quality.
  virtual bool fits(int /*v*/, const std::vector<int>& /*elements*/) const { return true; }
  // Vertex v has moved to stay, in `elements`: for what a quality keeps per vertex.
  virtual void moved(int /*v*/, const std::vector<int>& /*elements*/) {}
};

// Rows [0, vertices) of V lie on the surface. With a projector the movable ones among them
// slide on it; without, they stay.
struct SurfaceVertices {
  int vertices = 0;
  const SurfaceProjector* projector = nullptr;
};

class VertexSmoother {
 public:
  // V #V by 3, moved in place (`quality` reads it); E #E by k the vertices of each element;
  // edges the element's edges as pairs of its corners (columns of E).
  VertexSmoother(RowMatrixX3d& V, const RowMatrixXi& E, const std::vector<std::pair<int, int>>& edges,
                 ElementQuality& quality, SurfaceVertices surface);

  // In an element; off the surface, or on it and movable by the projector.
  bool movable(int v) const;

  // Gauss-Seidel sweeps of the smoothing move over `vertices` (movable ones), until one moves
  // none or after `iterations`.
  void sweeps(const std::vector<int>& vertices, int iterations);

  // Rounds of the max-min step on the movable vertices of those of `elements` below `below`,
  // worst elements first, until a round moves none or after `rounds`.
  void raise_worst(const std::vector<int>& elements, double below, int rounds);

  Heartbeat heartbeat;  // called before each vertex move of sweeps and raise_worst

 private:
  Eigen::RowVector3d place(int v, const Eigen::RowVector3d& x) const;
  std::pair<double, double> local(int v, std::vector<double>& corners) const;
  double corner_sum(int v) const;
  double soft_min(int v) const;
  std::pair<Eigen::RowVector3d, double> centre(int v) const;
  template <class Objective>
  Eigen::RowVector3d ascent(int v, double edge, Objective f);
  std::vector<Eigen::RowVector3d> candidates(int v);
  template <class Better>
  bool settle(int v, const std::vector<Eigen::RowVector3d>& moves, Better better);
  bool improve(int v);
  bool raise(int v);
  bool keep(int v, const Eigen::RowVector3d& old, const Eigen::RowVector3d& best);  // moves v to best

  RowMatrixX3d& V_;
  RowMatrixXi E_;
  ElementQuality& quality_;
  SurfaceVertices surface_;
  std::vector<std::vector<int>> elements_, neighbours_;  // per vertex
};

}  // namespace polycube::detail
