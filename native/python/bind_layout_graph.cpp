#include "common.h"

#include "polycube/coloring.h"
#include "polycube/layout_graph.h"
#include "polycube/shape_space.h"

namespace polycube::python {

namespace {

// Validate never raises for bad geometry: Blender lists every problem in its panel.
py::dict validate(const py::object& V, const py::object& F, const py::object& seams,
                  const py::object& max_errors_arg) {
  const int max_errors = non_negative_arg<int>(max_errors_arg, "max_errors");
  const auto v = to_matrix<RowMatrixX3d>(V, "V");
  const auto f = to_matrix<RowMatrixX3i>(F, "F");
  const auto s = to_matrix<RowMatrixX2i>(seams, "seams");
  LayoutGraphOptions options;
  options.max_errors = max_errors;
  LayoutGraphResult r;
  int dimension = 0;
  {
    py::gil_scoped_release release;
    r = build_layout_graph(v, f, s, options);
    if (r.report.ok()) {
      const ColoringResult c = color_arcs(r.graph, v, f);
      r.report.merge(c.report);
      if (c.report.ok()) {
        const ShapeSpaceResult sp = build_shape_space(r.graph, c.coloring);
        r.report.merge(sp.report);
        dimension = sp.space.dimension();
      }
    }
  }
  const LayoutGraph& g = r.graph;
  py::dict d;
  d["ok"] = r.report.ok();
  d["errors"] = error_list(r.report);
  d["omitted"] = r.report.omitted;
  d["nodes"] = g.num_nodes();
  d["arcs"] = g.num_arcs();
  d["patches"] = g.num_patches();
  d["genus"] = g.genus;
  d["inner_loops"] = g.inner_loops;
  d["reoriented"] = g.reoriented;
  d["unreferenced"] = g.unreferenced;
  d["dimension"] = dimension;
  return d;
}

}  // namespace

void bind_layout_graph(py::module_& m) {
  m.def("validate", &validate, py::arg("V"), py::arg("F"), py::arg("seams"),
        py::arg("max_errors") = 50,
        "Validate mesh and seam graph. Returns {ok, errors, omitted, nodes, arcs, patches, "
        "genus, inner_loops, reoriented (the triangles all faced inward and were reversed), "
        "unreferenced (vertices in no triangle: ignored), "
        "dimension}; never raises for bad geometry.");
}

}  // namespace polycube::python
