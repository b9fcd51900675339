// Polycube: the polyhedron of an embedding; its validity check is validity.cpp.
#include "polycube/polycube.h"

#include "face_geometry.h"

namespace polycube {

namespace {

// Hole-free convex pieces of the face, counter-clockwise seen from outside.
std::vector<std::vector<int>> face_polygons(const detail::FaceGeometry& f) {
  std::vector<detail::Ring> rings = f.rings;
  std::vector<int> ids;
  for (size_t k = 0; k < rings.size(); ++k) {
    ids.insert(ids.end(), f.loops[k].begin(), f.loops[k].end());
    // Seen from outside the 2D frame is mirrored when the face looks down its axis.
    if (f.sign < 0)
      for (auto& x : rings[k]) std::swap(x.x(), x.y());
  }
  detail::Ring points;
  for (const auto& ring : rings) points.insert(points.end(), ring.begin(), ring.end());
  std::vector<std::vector<int>> polygons =
      detail::convex_pieces(points, detail::triangulate(rings));
  for (auto& polygon : polygons)
    for (int& i : polygon) i = ids[i];
  return polygons;
}

// Turn at each corner seen from outside, accumulated per node: a right turn with the face on
// the left is a reflex (3 pi/2) face angle.
void count_reflex(const detail::FaceGeometry& f, std::vector<int>& reflex) {
  for (size_t k = 0; k < f.rings.size(); ++k) {
    const detail::Ring& r = f.rings[k];
    const int n = int(r.size());
    for (int i = 0; i < n; ++i) {
      const Eigen::Vector2d a = r[(i + n - 1) % n], b = r[i], c = r[(i + 1) % n];
      const Eigen::Vector2d d0 = b - a, d1 = c - b;
      const double turn = f.sign * (d0.x() * d1.y() - d0.y() * d1.x());
      if (turn < 0) ++reflex[f.loops[k][i]];
    }
  }
}

}  // namespace

Polycube build_polycube(const LayoutGraph& graph, const ShapeSpace& space,
                        const Eigen::VectorXd& offsets) {
  Polycube pc;
  pc.nodes = space.evaluate_offsets(offsets);
  pc.arc_lengths = space.arc_lengths(graph, offsets);
  std::vector<int> reflex(graph.num_nodes(), 0);
  for (int p = 0; p < graph.num_patches(); ++p) {
    const detail::FaceGeometry f = detail::face_geometry(graph, space, pc.nodes, p);
    pc.faces.push_back({p, f.axis, f.sign, f.loops, face_polygons(f)});
    count_reflex(f, reflex);
  }
  // Angle sum 3 + 2 * reflex quarter turns, so the angle defect is 4 - that.
  pc.curvature.resize(graph.num_nodes());
  for (int n = 0; n < graph.num_nodes(); ++n) pc.curvature[n] = 1 - 2 * reflex[n];
  pc.predetermined = predetermined_curvature(graph);
  return pc;
}

std::vector<int> predetermined_curvature(const LayoutGraph& graph) {
  std::vector<int> curvature(graph.num_nodes(), 0);
  auto single_quad = [&](int p) {
    const auto& loops = graph.patches[p].loops;
    return loops.size() == 1 && loops[0].arcs.size() == 4;
  };
  for (int n = 0; n < graph.num_nodes(); ++n) {
    const auto& ps = graph.node_patches[n];
    if (single_quad(ps[0]) && single_quad(ps[1]) && single_quad(ps[2])) curvature[n] = 1;
  }
  // A rectangular hole: every corner is reflex in the holed face.
  for (const Patch& patch : graph.patches)
    for (size_t k = 1; k < patch.loops.size(); ++k)
      if (patch.loops[k].arcs.size() == 4)
        for (int n : patch.loops[k].nodes) curvature[n] = -1;
  return curvature;
}

}  // namespace polycube
