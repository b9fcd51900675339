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
}

}  // namespace polycube::python
