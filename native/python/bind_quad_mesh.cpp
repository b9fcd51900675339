// Solution.quad_mesh() and quad_mesh(): integer polycube, polycube mesh, OpenSubdiv quads,
// pull-back, figures;
// quad_quality(): the same figures for any quad mesh (QuadriFlow's, for the comparison).
#include "common.h"

#include "polycube/quad_mesh.h"


namespace polycube::python {

namespace {

py::dict quality_dict(const QuadQuality& q) {
  using namespace py::literals;
  return py::dict("faces"_a = q.faces, "vertices"_a = q.vertices, "irregular"_a = q.irregular,
                  "min_scaled_jacobian"_a = q.min_scaled_jacobian, "mean_scaled_jacobian"_a = q.mean_scaled_jacobian,
                  "inverted"_a = q.inverted, "crushed"_a = q.crushed, "turned_over"_a = q.turned_over, "folded"_a = q.folded,
                  "min_surface_jacobian"_a = q.min_surface_jacobian, "hausdorff"_a = q.hausdorff,
                  "euler"_a = q.euler);
}

QuadMeshOptions options(const py::object& size, const py::object& faces, const py::object& level_arg,
                        const py::object& scheme_arg, const py::object& untangle, const py::object& creases) {
  const int level = arg<int>(level_arg, "level");
  const std::string scheme = arg<std::string>(scheme_arg, "scheme");
  if (!size.is_none() && !faces.is_none()) throw py::value_error("give size or faces, not both");
  QuadMeshOptions o;
  if (!size.is_none()) o.grid.size = positive_arg<double>(size, "size");
  if (!faces.is_none()) o.faces = positive_arg<int>(faces, "faces");
  if (level < 0 || level > 8) throw py::value_error("level must be in 0..8");
  o.refine.level = level;
  if (scheme != "bilinear" && scheme != "catmark") throw py::value_error("scheme must be 'bilinear' or 'catmark'");
  o.refine.scheme = scheme == "catmark" ? RefineOptions::Scheme::CatmullClark : RefineOptions::Scheme::Bilinear;
  o.untangle.enabled = arg<bool>(untangle, "untangle");
  o.untangle.crease_angle = arg<double>(creases, "creases");
  if (!(o.untangle.crease_angle >= 0 && o.untangle.crease_angle < 180))
    throw py::value_error("creases must be an angle in [0, 180) degrees");
  return o;
}

// The Sec. 6.2 pipeline on what `solution` was solved from.
py::dict quad_mesh_py(const std::shared_ptr<Solution>& solution, const QuadMeshOptions& o, const py::object& progress,
                      std::optional<double> solve_ms = {}) {
  const QuadMeshResult r = run_mesher(o, progress, [&](const QuadMeshOptions& with) { return quad_mesh(*solution, with); });
  py::dict d = json_dict(quad_mesh_stats(r));
  d["V"] = r.mesh.V;
  d["Q"] = r.mesh.Q;
  d["face_patch"] = r.mesh.face_patch;
  d["scaled_jacobian"] = r.quality.scaled_jacobian;
  d["surface_jacobian"] = r.quality.surface_jacobian;
  d["node_vertex"] = r.mesh.node_vertex;
  d["V_polycube"] = r.mesh.V_polycube;
  d["offsets"] = r.cube.offsets;
  d["arc_cells"] = r.cube.arc_cells;
  d["solution"] = solution;
  d["time_ms"] = mesher_times(r.time_ms, solve_ms);
  return d;
}

py::dict quad_quality_py(const py::object& V, const py::object& Q, const py::object& V_ref,
                         const py::object& F_ref) {
  const auto v = to_vertices(V, "V");
  const auto q = to_matrix<RowMatrixX4i>(Q, "Q");
  const auto vr = to_vertices(V_ref, "V_ref");
  const auto fr = to_matrix<RowMatrixX3i>(F_ref, "F_ref");
  if (q.size() && (q.minCoeff() < 0 || q.maxCoeff() >= v.rows())) throw py::value_error("Q refers to missing vertices");
  if (fr.size() && (fr.minCoeff() < 0 || fr.maxCoeff() >= vr.rows()))
    throw py::value_error("F_ref refers to missing vertices");
  if (!fr.rows()) throw py::value_error("F_ref must not be empty");
  QuadQuality out;
  {
    py::gil_scoped_release release;
    out = quad_quality(v, q, vr, fr);
  }
  py::dict d = quality_dict(out);
  d["scaled_jacobian"] = out.scaled_jacobian;
  d["surface_jacobian"] = out.surface_jacobian;
  return d;
}

const char* const kQuadMeshResult =
    "Returns a dict: V (p,3), Q (q,4), face_patch (q,), scaled_jacobian and surface_jacobian (q,)\n"
    "(per quad, as quad_quality's), node_vertex, V_polycube, offsets and arc_cells (the integer\n"
    "polycube), solution, time_ms (per stage and total), and the CLI JSON's figures: the\n"
    "quad_quality ones, coarse_faces, corners, size, moved, onto_solution (the map onto the\n"
    "integer polycube folded, so the layout went through the solution's polycube mesh).";

}  // namespace

void bind_quad_mesh(py::module_& m) {
  py::object solution = m.attr("Solution");
  solution.attr("quad_mesh") = py::cpp_function(
      [](const std::shared_ptr<Solution>& self, const py::object& size, const py::object& faces, const py::object& level,
         const py::object& scheme, const py::object& untangle, const py::object& creases,
         const py::object& progress) {
        return quad_mesh_py(self, options(size, faces, level, scheme, untangle, creases), progress);
      },
      py::name("quad_mesh"), py::is_method(solution), py::kw_only(), py::arg("size") = py::none(),
      py::arg("faces") = py::none(), py::arg("level") = 1, py::arg("scheme") = "bilinear",
      py::arg("untangle") = true, py::arg("creases") = 0.0, py::arg("progress") = py::none(),
      (std::string("Quad mesh of the mesh this solution was solved from, through its polycube (paper\n"
                   "Sec. 6.2), keeping the lengths and separations it was solved with. size: cell size\n"
                   "of the integer polycube in units of the bbox diagonal (default 0.05), or faces:\n"
                   "target quad count after refinement; level: uniform OpenSubdiv levels (4^level quads\n"
                   "per cell); scheme: 'bilinear' or 'catmark'; untangle: move the vertices on the\n"
                   "surface where quads fold (off: as pulled back); creases: with untangle, quad edges\n"
                   "move onto the input's sharp edges inside faces (dihedral above this many degrees)\n"
                   "that no seam follows (0: off; 45 for CAD parts); progress: callable(done, total)\n"
                   "after each stage, returning False cancels (polycube.Cancelled). ") +
       kQuadMeshResult).c_str());
  m.def(
      "quad_mesh",
      [m](const py::object& V, const py::object& F, const py::object& seams, const py::object& size,
          const py::object& faces, const py::object& level, const py::object& scheme, const py::object& untangle,
          const py::object& creases, const py::object& progress, const py::kwargs& kw) {
        const QuadMeshOptions o = options(size, faces, level, scheme, untangle, creases);
        const Solved in = solved(m, V, F, seams, kw);
        return quad_mesh_py(in.solution, o, progress, in.solve_ms);
      },
      py::arg("V"), py::arg("F"), py::arg("seams"), py::kw_only(), py::arg("size") = py::none(),
      py::arg("faces") = py::none(), py::arg("level") = 1, py::arg("scheme") = "bilinear",
      py::arg("untangle") = true, py::arg("creases") = 0.0, py::arg("progress") = py::none(),
      (std::string("quad_mesh(V (n,3), F (m,3), seams (k,2), *, size, faces, level, scheme, untangle,\n"
                   "creases, progress, **solve keywords): solve(V, F, seams, **keywords).quad_mesh(...), once;\n"
                   "time_ms adds solve. ") +
       kQuadMeshResult).c_str());
  m.def("quad_quality", &quad_quality_py, py::arg("V"), py::arg("Q"), py::arg("V_ref"), py::arg("F_ref"),
        "Figures of any quad mesh V (p,3), Q (q,4) against the surface V_ref (n,3), F_ref (m,3): faces,\n"
        "vertices, irregular (valence != 4), min/mean scaled Jacobian (Verdict), inverted (<= 0),\n"
        "crushed (shortest edge under 1 % of the median quad's: collapsed, which the scaled\n"
        "Jacobian does not see), turned_over (centre normal against V_ref's normal there: quads flipped whole, which the\n"
        "scaled Jacobian scores positive), folded and min_surface_jacobian (corners against the\n"
        "normal of V_ref's triangle closest to a point just inside each: quads bent over a sharp edge),\n"
        "hausdorff (two-sided, sampled, relative to V_ref's bbox diagonal), euler; per quad (q,):\n"
        "scaled_jacobian and surface_jacobian, the least corner by each measure (inverted and\n"
        "folded count those <= 0).");
}

}  // namespace polycube::python
