// Solution.hex_mesh() and hex_mesh(): the boundary quads, hex grid, harmonic interior, untangling,
// smoothing, figures.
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

HexMeshOptions options(const py::object& size, const py::object& cells, const py::object& padding) {
  if (!size.is_none() && !cells.is_none()) throw py::value_error("give size or cells, not both");
  HexMeshOptions o;
  if (!size.is_none()) o.grid.size = positive_arg<double>(size, "size");
  if (!cells.is_none()) o.grid.cells = positive_arg<int>(cells, "cells");
  o.layout.padding = arg<bool>(padding, "padding");
  return o;
}

// The Sec. 6.3 pipeline on what `solution` was solved from.
py::dict hex_mesh_py(const std::shared_ptr<Solution>& solution, const HexMeshOptions& o, const py::object& progress,
                     std::optional<double> solve_ms = {}) {
  const HexMeshResult r = run_mesher(o, progress, [&](const HexMeshOptions& with) { return hex_mesh(*solution, with); });
  py::dict d = json_dict(hex_mesh_stats(r));
  d["V"] = r.mesh.V;
  d["H"] = r.mesh.H;
  d["V_polycube"] = r.mesh.V_polycube;
  d["surface"] = r.mesh.surface;
  d["scaled_jacobian"] = r.quality.scaled_jacobian;
  d["boundary"] = r.quality.boundary;
  d["boundary_surface_jacobian"] = r.quality.boundary_surface_jacobian;
  d["surface_cells"] = r.cube.cells;
  d["solution"] = solution;
  d["time_ms"] = mesher_times(r.time_ms, solve_ms);
  return d;
}

const char* const kHexMeshResult =
    "Returns a dict: V (p,3), H (h,8) in VTK order, V_polycube (p,3), surface (rows of V on the\n"
    "surface first), scaled_jacobian (h,) per hex, boundary (b,4) the boundary quads and\n"
    "boundary_surface_jacobian (b,) per quad (as quad_quality's surface_jacobian), surface_cells,\n"
    "solution, time_ms (per stage and total), and the CLI JSON's figures: cells, padding (hex\n"
    "counts), hexes, vertices,\n"
    "min/mean_scaled_jacobian, inverted, crushed (shortest edge under 1 % of the median hex's:\n"
    "crushed flat, which the scaled Jacobian does not see), histogram (20 bins over [-1, 1]),\n"
    "boundary_quads,\n"
    "boundary_euler, boundary_folded (boundary quads folded against the input, as quad_quality's),\n"
    "hausdorff, initial_inverted (hexes the harmonic start inverted), size,\n"
    "onto_solution.";

}  // namespace

void bind_hex_mesh(py::module_& m) {
  py::object solution = m.attr("Solution");
  solution.attr("hex_mesh") = py::cpp_function(
      [](const std::shared_ptr<Solution>& self, const py::object& size, const py::object& cells,
         const py::object& padding, const py::object& progress) { return hex_mesh_py(self, options(size, cells, padding), progress); },
      py::name("hex_mesh"), py::is_method(solution), py::kw_only(), py::arg("size") = py::none(),
      py::arg("cells") = py::none(), py::arg("padding") = true, py::arg("progress") = py::none(),
      (std::string("All-hex mesh of the interior of the mesh this solution was solved from, through its\n"
                   "polycube (paper Sec. 6.3), keeping the lengths and separations it was solved with.\n"
                   "size: cell size of the integer polycube in units of the bbox diagonal (default\n"
                   "0.05), or cells: about this many unit cells on the surface; padding: one layer of\n"
                   "hexes along the surface; progress: callable(done, total) after each stage,\n"
                   "returning False cancels (polycube.Cancelled). ") +
       kHexMeshResult).c_str());
  m.def(
      "hex_mesh",
      [m](const py::object& V, const py::object& F, const py::object& seams, const py::object& size,
          const py::object& cells, const py::object& padding, const py::object& progress, const py::kwargs& kw) {
        const HexMeshOptions o = options(size, cells, padding);
        const Solved in = solved(m, V, F, seams, kw);
        return hex_mesh_py(in.solution, o, progress, in.solve_ms);
      },
      py::arg("V"), py::arg("F"), py::arg("seams"), py::kw_only(), py::arg("size") = py::none(),
      py::arg("cells") = py::none(), py::arg("padding") = true, py::arg("progress") = py::none(),
      (std::string("hex_mesh(V (n,3), F (m,3), seams (k,2), *, size, cells, padding, progress, **solve\n"
                   "keywords): solve(V, F, seams, **keywords).hex_mesh(...), once; time_ms adds solve. ") +
       kHexMeshResult).c_str());
  m.def(
      "write_hex_mesh",
      [](const py::object& path_arg_, const py::object& V, const py::object& H) {
        const std::string path = path_arg(path_arg_, "path");
        const auto v = to_vertices(V, "V");
        const auto h = checked_hexes(H, v.rows());
        file_errors_as_value_error([&] { write_hex_mesh(path, v, h); });
      },
      py::arg("path"), py::arg("V"), py::arg("H"),
      "Write a hex mesh: MEDIT .mesh or legacy VTK .vtk (cell type 12), by the extension; H in "
      "VTK hexahedron order. ValueError when the file cannot be written.");
  m.def(
      "read_hex_mesh",
      [](const py::object& path_arg_) {
        const std::string path = path_arg(path_arg_, "path");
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
  m.def(
      "hex_faces",
      [](const py::object& H) {
        const HexFaces f = hex_faces(to_matrix<RowMatrixX8i>(H, "H"));
        return py::make_tuple(f.quads, f.hexes);
      },
      py::arg("H"),
      "(Q (q,4), hexes (q,2)): every face of the hexes H (h,8, VTK order) once, counter-clockwise "
      "seen from outside its first hex, and the hexes on either side (-1 on the boundary), in "
      "order of first appearance. ValueError for a face of more than two hexes.");
}

}  // namespace polycube::python
