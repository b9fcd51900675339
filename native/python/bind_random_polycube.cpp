// pybind11 glue for the seeded random-polycube generator (the shared test fixture).
#include "polycube/random_polycube.h"

#include <pybind11/eigen.h>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <cstdint>

namespace py = pybind11;

namespace {

py::dict to_dict(const polycube::RandomPolycube& p) {
  using namespace py::literals;
  const py::array_t<std::int32_t> corner_vertices(static_cast<py::ssize_t>(p.corner_vertices.size()),
                                                  p.corner_vertices.data());
  return py::dict("V"_a = p.V, "F"_a = p.F, "seams"_a = p.seams, "corners"_a = p.corners,
                  "corner_vertices"_a = corner_vertices, "nodes"_a = p.nodes, "arcs"_a = p.arcs,
                  "patches"_a = p.patches, "genus"_a = p.genus, "inner_loops"_a = p.inner_loops,
                  "rotation"_a = p.rotation, "scale"_a = p.scale, "translation"_a = p.translation);
}

}  // namespace

void bind_random_polycube(py::module_& m) {
  m.def(
      "random_polycube",
      [](std::uint64_t seed, int genus, int boxes, bool face_with_hole, int pillars, int teeth,
         double tooth, int target_triangles, double smooth, double bend, double noise,
         bool random_pose) {
        polycube::RandomPolycubeOptions o;
        o.seed = seed;
        o.genus = genus;
        o.boxes = boxes;
        o.face_with_hole = face_with_hole;
        o.pillars = pillars;
        o.teeth = teeth;
        o.tooth = tooth;
        o.target_triangles = target_triangles;
        o.smooth = smooth;
        o.bend = bend;
        o.noise = noise;
        o.random_pose = random_pose;
        polycube::RandomPolycube p;
        {
          py::gil_scoped_release release;
          p = polycube::random_polycube(o);  // invalid options: std::invalid_argument
        }
        return to_dict(p);
      },
      py::arg("seed") = 1, py::arg("genus") = 0, py::arg("boxes") = 3,
      py::arg("face_with_hole") = true, py::arg("pillars") = 0, py::arg("teeth") = 0,
      py::arg("tooth") = 0.01, py::arg("target_triangles") = 4000, py::arg("smooth") = 0.0, py::arg("bend") = 0.0,
      py::arg("noise") = 0.0, py::arg("random_pose") = true,
      R"doc(Seeded random polycube with known truth (the shared test fixture).

Returns a dict: V (#V x 3 float64, deformed and posed), F (#F x 3 int32, counter-clockwise
seen from outside), seams (#S x 2 int32, every mesh edge on a polycube edge), corners
(#N x 3 float64, posed but not deformed), corner_vertices (#N int32), the truth nodes, arcs,
patches, genus, inner_loops, and the pose rotation (3 x 3), scale, translation (3,) with
world = scale * rotation @ p + translation. pillars > 0 gives a plate with pillars x pillars
pillars (6 + 5 * pillars**2 patches) and ignores genus and boxes; teeth > 0 a comb: a bar with
`teeth` teeth (4n + 6 patches) whose widths, heights and gaps are tooth * [1, 2]. Raises ValueError for
options out of range; the same options always give bit-identical output.)doc");
}
