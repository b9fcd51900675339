// quad_mesh(): solve, integer polycube, polycube mesh, OpenSubdiv quads, pull-back, figures;
// quad_quality(): the same figures for any quad mesh (QuadriFlow's, for the comparison).
#include "common.h"

#include "polycube/quad_mesh.h"


namespace polycube::python {

namespace {

py::dict quality_dict(const QuadQuality& q) {
  py::dict d;
  d["faces"] = q.faces;
  d["vertices"] = q.vertices;
  d["irregular"] = q.irregular;
  d["min_scaled_jacobian"] = q.min_scaled_jacobian;
  d["mean_scaled_jacobian"] = q.mean_scaled_jacobian;
  d["inverted"] = q.inverted;
  d["turned_over"] = q.turned_over;
  d["hausdorff"] = q.hausdorff;
  d["euler"] = q.euler;
  return d;
}

QuadMeshOptions options(const py::object& size, const py::object& faces, int level, const std::string& scheme,
                        bool untangle) {
  if (!size.is_none() && !faces.is_none()) throw py::value_error("give size or faces, not both");
  QuadMeshOptions o;
  if (!size.is_none()) {
    o.grid.size = size.cast<double>();
    if (!(o.grid.size > 0)) throw py::value_error("size must be positive");
  }
  if (!faces.is_none()) {
    o.faces = faces.cast<int>();
    if (o.faces <= 0) throw py::value_error("faces must be positive");
  }
  if (level < 0 || level > 8) throw py::value_error("level must be in 0..8");
  o.refine.level = level;
  if (scheme != "bilinear" && scheme != "catmark") throw py::value_error("scheme must be 'bilinear' or 'catmark'");
  o.refine.scheme = scheme == "catmark" ? RefineOptions::Scheme::CatmullClark : RefineOptions::Scheme::Bilinear;
  o.untangle.enabled = untangle;
  return o;
}

py::dict quad_mesh_py(py::module_ m, const py::object& V, const py::object& F, const py::object& seams,
                      const py::object& size, const py::object& faces, int level, const std::string& scheme,
                      bool untangle, const py::object& progress, const py::kwargs& kw) {
  const QuadMeshOptions o = options(size, faces, level, scheme, untangle);
  const MesherInput in = mesher_input(m, V, F, seams, kw);
  const auto& solution = in.solution;
  const QuadMeshResult r = with_progress(progress, [&](const Progress& watch) {
    QuadMeshOptions with = o;
    with.progress = watch;
    return quad_mesh(*solution, in.V, in.F, in.constraints, with);
  });
  if (!r.report.ok()) raise(r.report);
  py::dict d = quality_dict(r.quality);
  d["V"] = r.mesh.V;
  d["Q"] = r.mesh.Q;
  d["face_patch"] = r.mesh.face_patch;
  d["node_vertex"] = r.mesh.node_vertex;
  d["V_polycube"] = r.mesh.V_polycube;
  d["coarse_faces"] = r.mesh.coarse_faces;
  d["corners"] = solution->graph.num_nodes();
  d["size"] = r.cube.size;
  d["offsets"] = r.cube.offsets;
  d["arc_cells"] = r.cube.arc_cells;
  d["moved"] = r.cube.moved;
  d["onto_solution"] = r.onto_solution;
  d["solution"] = solution;
  d["time_ms"] = mesher_times(in.solve_ms, r.time_ms);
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
  return quality_dict(out);
}

}  // namespace

void bind_quad_mesh(py::module_& m) {
  m.def(
      "quad_mesh",
      [m](const py::object& V, const py::object& F, const py::object& seams, const py::object& size,
          const py::object& faces, int level, const std::string& scheme, bool untangle, const py::object& progress,
          const py::kwargs& kw) {
        return quad_mesh_py(m, V, F, seams, size, faces, level, scheme, untangle, progress, kw);
      },
      py::arg("V"), py::arg("F"), py::arg("seams"), py::kw_only(), py::arg("size") = py::none(),
      py::arg("faces") = py::none(), py::arg("level") = 1, py::arg("scheme") = "bilinear",
      py::arg("untangle") = true, py::arg("progress") = py::none(),
      "Quad mesh of (V (n,3), F (m,3)) with seams (k,2) through its polycube (paper Sec. 6.2).\n"
      "size: cell size of the integer polycube in units of the bbox diagonal (default 0.05), or\n"
      "faces: target quad count after refinement; level: uniform OpenSubdiv levels (4^level quads\n"
      "per cell); scheme: 'bilinear' or 'catmark'; untangle: move the vertices on the surface where\n"
      "quads fold (off: as pulled back); progress: callable(done, total) after each stage, returning\n"
      "False cancels (polycube.Cancelled); other keywords go to solve(). Returns a dict:\n"
      "V (p,3), Q (q,4), face_patch (q,), node_vertex, V_polycube, the quad_quality figures,\n"
      "coarse_faces, corners, size, onto_solution (the map onto the integer polycube folded, so the\n"
      "layout went through the solution's polycube mesh), time_ms (per stage and total).");
  m.def("quad_quality", &quad_quality_py, py::arg("V"), py::arg("Q"), py::arg("V_ref"), py::arg("F_ref"),
        "Figures of any quad mesh V (p,3), Q (q,4) against the surface V_ref (n,3), F_ref (m,3): faces,\n"
        "vertices, irregular (valence != 4), min/mean scaled Jacobian (Verdict), inverted (<= 0),\n"
        "turned_over (centre normal against V_ref's normal there: quads flipped whole, which the\n"
        "scaled Jacobian scores positive), "
        "hausdorff (two-sided, sampled, relative to V_ref's bbox diagonal), euler.");
}

}  // namespace polycube::python
