#include "face_geometry.h"

#include <algorithm>
#include <cmath>

namespace polycube::detail {

FaceGeometry face_geometry(const LayoutGraph& graph, const ShapeSpace& space,
                           const RowMatrixX3d& nodes, int patch) {
  FaceGeometry f;
  f.patch = patch;
  f.axis = space.patch_axis[patch];
  f.u = (f.axis + 1) % 3;
  f.v = (f.axis + 2) % 3;
  const std::vector<Loop>& loops = graph.patches[patch].loops;
  std::vector<double> areas;
  std::vector<Ring> rings;
  for (const Loop& loop : loops) {
    Ring ring;
    for (int n : loop.nodes) ring.emplace_back(nodes(n, f.u), nodes(n, f.v));
    areas.push_back(signed_area(ring));
    rings.push_back(std::move(ring));
  }
  // The graph's loops[0] is the mesh's guess; the embedding decides which loop is outer.
  const int outer = int(std::max_element(areas.begin(), areas.end(),
                                         [](double a, double b) {
                                           return std::abs(a) < std::abs(b);
                                         }) -
                        areas.begin());
  f.loop_order.push_back(outer);
  for (int k = 0; k < int(loops.size()); ++k)
    if (k != outer) f.loop_order.push_back(k);
  for (int k : f.loop_order) {
    f.loops.push_back(loops[k].nodes);
    f.arcs.push_back(loops[k].arcs);
    f.rings.push_back(rings[k]);
    f.areas.push_back(areas[k]);
  }
  f.sign = f.areas[0] >= 0.0 ? 1 : -1;
  return f;
}

}  // namespace polycube::detail
