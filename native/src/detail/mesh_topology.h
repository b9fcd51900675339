// Half-edge connectivity of a triangle mesh from F alone, in linear time (CSR of outgoing
// half-edges per vertex). Half-edge h = 3f + i runs from F(f,i) to F(f,(i+1)%3).
#pragma once

#include "polycube/types.h"

#include <vector>

namespace polycube::detail {

struct MeshTopology {
  const RowMatrixX3i* F = nullptr;
  int num_vertices = 0;
  std::vector<int> out_start;  // #V+1
  std::vector<int> out_he;     // outgoing half-edges grouped by source vertex, ascending h
  // The same groups sorted by (target, h), with the targets beside them: count, find and the
  // twins search them, so a vertex of valence n costs n log n, not n^2 (a cone's apex).
  std::vector<int> by_target, sorted_to;
  std::vector<int> twin;       // #3F, -1 where the edge is not shared by exactly one opposite h

  int from(int h) const { return (*F)(h / 3, h % 3); }
  int to(int h) const { return (*F)(h / 3, (h % 3 + 1) % 3); }
  static int face(int h) { return h / 3; }
  static int prev(int h) { return h - h % 3 + (h % 3 + 2) % 3; }
  static int next(int h) { return h - h % 3 + (h % 3 + 1) % 3; }
  // Next outgoing half-edge counter-clockwise around from(h) (seen from outside), -1 at a gap.
  int rotate_ccw(int h) const { return twin[prev(h)]; }
  // Number of half-edges a -> b (0 if the edge does not exist in that direction).
  int count(int a, int b) const;
  // The half-edge a -> b of least index, or -1.
  int find(int a, int b) const;
};

// F must have all indices in [0, num_vertices).
MeshTopology build_topology(const RowMatrixX3i& F, int num_vertices);

}  // namespace polycube::detail
