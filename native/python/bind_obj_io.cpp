#include "common.h"

#include "polycube/obj_io.h"

namespace polycube::python {

void bind_obj_io(py::module_& m) {
  m.def(
      "read_mesh",
      [](const py::object& path_arg_) {
        const std::string path = path_arg(path_arg_, "path");
        const ObjMesh mesh = file_errors_as_value_error([&] { return read_mesh(path); });
        if (!mesh.report.ok()) raise(mesh.report);
        py::dict d;
        d["V"] = py::cast(mesh.V);
        d["F"] = py::cast(mesh.F);
        d["seams"] = py::cast(mesh.lines);
        return d;
      },
      py::arg("path"),
      "Read a mesh the CLI reads: OBJ (polygons fanned, 'l' elements as seams) or OFF (by the "
      "'.off' suffix, no seams). Returns {V (n,3) float, F (m,3) int32, seams (k,2) int32}; "
      "ValueError with the file and line on unreadable input, PolycubeError "
      "(non_finite_coordinate, naming the vertices) for a NaN or infinite coordinate.");
  m.def(
      "write_obj",
      [](const std::string& path, const py::object& V, const std::vector<std::vector<int>>& polygons,
         const py::object& lines) {
        const auto v = to_vertices(V, "V");
        const auto l = to_matrix<RowMatrixX2i>(lines, "lines");
        for (const auto& poly : polygons) {
          if (poly.size() < 3) throw py::value_error("polygons must have at least 3 vertices");
          for (int i : poly)
            if (i < 0 || i >= v.rows()) throw py::value_error("polygons refer to missing vertices");
        }
        if (l.size() && (l.minCoeff() < 0 || l.maxCoeff() >= v.rows()))
          throw py::value_error("lines refer to missing vertices");
        file_errors_as_value_error([&] { write_obj(path, v, polygons, l); });
      },
      py::arg("path"), py::arg("V"), py::arg("polygons"), py::arg("lines"),
      "Write what read_mesh reads: V (n,3), polygons (lists of >= 3 vertex ids) as `f`, lines (k,2) "
      "vertex pairs (the seams) as `l` elements, full double precision. ValueError when the file "
      "cannot be written.");
}

}  // namespace polycube::python
