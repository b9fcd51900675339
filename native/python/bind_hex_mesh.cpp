// hex_mesh(): solve, then the boundary quads, hex grid, harmonic interior, untangling, smoothing,
// figures.
#include "common.h"

#include "polycube/hex_io.h"
#include "polycube/hex_mesh.h"


namespace polycube::python {

namespace {

Eigen::VectorXd scaled_jacobians(const RowMatrixX3d& V, const RowMatrixX8i& H) {
  Eigen::VectorXd out(H.rows());
  for (Eigen::Index h = 0; h < H.rows(); ++h) out[h] = hex_scaled_jacobian(V, H.row(h));
  return out;
}

RowMatrixX8i checked_hexes(const py::object& H, Eigen::Index num_vertices) {
  const auto h = to_matrix<RowMatrixX8i>(H, "H");
  if (h.size() && (h.minCoeff() < 0 || h.maxCoeff() >= num_vertices))
    throw py::value_error("H refers to missing vertices");
  return h;
}

HexMeshOptions options(const py::object& size, const py::object& cells, bool padding) {
  if (!size.is_none() && !cells.is_none()) throw py::value_error("give size or cells, not both");
  HexMeshOptions o;
  if (!size.is_none()) {
    o.grid.size = size.cast<double>();
    if (!(o.grid.size > 0)) throw py::value_error("size must be positive");
  }
  if (!cells.is_none()) {
    o.grid.cells = cells.cast<int>();
    if (o.grid.cells <= 0) throw py::value_error("cells must be positive");
  }
  o.layout.padding = padding;
  return o;
}

py::dict hex_mesh_py(py::module_ m, const py::object& V, const py::object& F, const py::object& seams,
                     const py::object& size, const py::object& cells, bool padding, const py::object& progress,
                     const py::kwargs& kw) {
  const HexMeshOptions o = options(size, cells, padding);
  const MesherInput in = mesher_input(m, V, F, seams, kw);
  const auto& solution = in.solution;
  const HexMeshResult r = with_progress(progress, [&](const Progress& watch) {
    HexMeshOptions with = o;
    with.progress = watch;
    return hex_mesh(*solution, in.V, in.F, in.constraints, with);
  });
  if (!r.report.ok()) raise(r.report);
  const HexQuality& q = r.quality;
  py::dict d;
  d["V"] = r.mesh.V;
  d["H"] = r.mesh.H;
  d["V_polycube"] = r.mesh.V_polycube;
  d["surface"] = r.mesh.surface;
  d["cells"] = r.mesh.cells;
  d["padding"] = r.mesh.padding;
  d["scaled_jacobian"] = scaled_jacobians(r.mesh.V, r.mesh.H);
  d["hexes"] = q.hexes;
  d["vertices"] = q.vertices;
  d["min_scaled_jacobian"] = q.min_scaled_jacobian;
  d["mean_scaled_jacobian"] = q.mean_scaled_jacobian;
  d["inverted"] = q.inverted;
  d["histogram"] = q.histogram;
  d["boundary_quads"] = q.boundary_quads;
  d["boundary_euler"] = q.boundary_euler;
  d["hausdorff"] = q.hausdorff;
  d["initial_inverted"] = r.initial_inverted;
  d["onto_solution"] = r.onto_solution;
  d["size"] = r.cube.size;
  d["surface_cells"] = r.cube.cells;
  d["solution"] = solution;
  d["time_ms"] = mesher_times(in.solve_ms, r.time_ms);
  return d;
}

}  // namespace

void bind_hex_mesh(py::module_& m) {
  m.def(
      "hex_mesh",
      [m](const py::object& V, const py::object& F, const py::object& seams, const py::object& size,
          const py::object& cells, bool padding, const py::object& progress, const py::kwargs& kw) {
        return hex_mesh_py(m, V, F, seams, size, cells, padding, progress, kw);
      },
      py::arg("V"), py::arg("F"), py::arg("seams"), py::kw_only(), py::arg("size") = py::none(),
      py::arg("cells") = py::none(), py::arg("padding") = true, py::arg("progress") = py::none(),
      "All-hex mesh of the interior of (V (n,3), F (m,3)) with seams (k,2) through its polycube\n"
      "(paper Sec. 6.3). size: cell size of the integer polycube in units of the bbox diagonal\n"
      "(default 0.05), or cells: about this many unit cells on the surface; padding: one layer of\n"
      "hexes along the surface; progress: callable(done, total) after each stage, returning False\n"
      "cancels (polycube.Cancelled); other keywords go to solve(). Returns a dict: V (p,3), H (h,8) in\n"
      "VTK order, V_polycube (p,3), surface (rows of V on the surface first), cells, padding (hex\n"
      "counts), hexes, vertices, min/mean_scaled_jacobian, inverted, histogram (20 bins over\n"
      "[-1, 1]), boundary_quads, boundary_euler, hausdorff, initial_inverted (hexes the harmonic\n"
      "start inverted), onto_solution, size,\n"
      "surface_cells, solution, time_ms (per stage and total), scaled_jacobian (h,) per hex.");
  m.def(
      "write_hex_mesh",
      [](const std::string& path, const py::object& V, const py::object& H) {
        const auto v = to_vertices(V, "V");
        const auto h = checked_hexes(H, v.rows());
        file_errors_as_value_error([&] { write_hex_mesh(path, v, h); });
      },
      py::arg("path"), py::arg("V"), py::arg("H"),
      "Write a hex mesh: MEDIT .mesh or legacy VTK .vtk (cell type 12), by the extension; H in "
      "VTK hexahedron order. ValueError when the file cannot be written.");
  m.def(
      "read_hex_mesh",
      [](const std::string& path) {
        const HexMeshFile f = file_errors_as_value_error([&] { return read_hex_mesh(path); });
        return py::make_tuple(f.V, f.H);
      },
      py::arg("path"), "Read a .mesh / .vtk hex mesh written by write_hex_mesh: (V, H).");
  m.def(
      "hex_scaled_jacobians",
      [](const py::object& V, const py::object& H) {
        const auto v = to_vertices(V, "V");
        return scaled_jacobians(v, checked_hexes(H, v.rows()));
      },
      py::arg("V"), py::arg("H"),
      "(h,) scaled Jacobian of each hex (Verdict: the minimum over the 8 corners of the "
      "normalised triple product of the corner's edges), H in VTK order.");
}

}  // namespace polycube::python
