// Solution.parameterize(): the polycube mesh as numpy arrays.
#include "common.h"

#include "polycube/parameterization.h"

namespace polycube::python {

namespace {

ParameterizationOptions parameterization_options(const py::kwargs& kw) {
  ParameterizationOptions o;
  for (const auto& [key, value] : kw) {
    const std::string k = py::str(key);
    if (k == "weights") {
      const std::string w = value.cast<std::string>();
      if (w != "cotangent" && w != "uniform") throw py::value_error("weights must be 'cotangent' or 'uniform'");
      o.weights = w == "uniform" ? ParameterizationOptions::Weights::Uniform
                                 : ParameterizationOptions::Weights::Cotangent;
    } else if (k == "cotangent_floor") {
      o.cotangent_floor = value.cast<double>();
      if (!(o.cotangent_floor > 0)) throw py::value_error("cotangent_floor must be positive");
    } else if (k == "uv_margin") {
      o.uv.margin = value.cast<double>();
      if (!(o.uv.margin >= 0 && o.uv.margin < 0.5)) throw py::value_error("uv_margin must be in [0, 0.5)");
    } else if (k == "relax") {
      o.relax.enabled = value.cast<bool>();
    } else if (k == "relax_theta") {
      o.relax.theta = value.cast<double>();
      if (!(o.relax.theta >= 0 && o.relax.theta <= 1)) throw py::value_error("relax_theta must be in [0, 1]");
    } else if (k == "relax_iterations") {
      o.relax.iterations = value.cast<int>();
      if (o.relax.iterations < 0) throw py::value_error("relax_iterations must be >= 0");
    } else if (k != "coefficients") {
      throw py::type_error("parameterize() got an unexpected keyword argument '" + k + "'");
    }
  }
  return o;
}

// The solution moved along its shape space (the sliders), with the polycube and validity of
// that point.
Solution at_coefficients(const Solution& s, const py::object& c) {
  const Eigen::VectorXd coefficients = c.cast<Eigen::VectorXd>();
  if (coefficients.size() != s.embedding.space.dimension())
    throw py::value_error("coefficients must have length " + std::to_string(s.embedding.space.dimension()));
  Solution moved = s;
  moved.embedding.offsets = s.embedding.space.offsets(s.embedding.offsets, coefficients);
  moved.polycube = build_polycube(moved.graph, moved.embedding.space, moved.embedding.offsets);
  moved.validity = check_validity(moved.graph, moved.embedding.space, moved.embedding.offsets,
                                  moved.embedding.validity);
  return moved;
}

py::dict to_dict(const ParameterizationResult& r) {
  const Parameterization& p = r.param;
  py::dict d;
  d["V"] = p.V;
  d["F"] = p.F;
  d["face_patch"] = p.face_patch;
  d["parent_face"] = p.parent_face;
  d["V_mesh"] = p.V_mesh;
  d["uv"] = p.uv;
  d["inverted"] = p.inverted;
  d["degenerate"] = p.degenerate;
  d["split_vertices"] = p.split_vertices;
  d["initial_folds"] = p.initial_folds;
  d["untangled_patches"] = p.untangled_patches;
  d["dirichlet_mean"] = p.dirichlet_mean;
  d["dirichlet_max"] = p.dirichlet_max;
  d["area_ratio_mean"] = p.area_ratio_mean;
  d["area_ratio_max"] = p.area_ratio_max;
  d["time_ms"] = r.time_ms;
  return d;
}

py::dict parameterize_py(const Solution& s, const py::object& V, const py::object& F,
                         const py::kwargs& kw) {
  const auto v = to_matrix<RowMatrixX3d>(V, "V");
  const auto f = to_matrix<RowMatrixX3i>(F, "F");
  const ParameterizationOptions options = parameterization_options(kw);
  const bool moved = kw.contains("coefficients") && !kw["coefficients"].is_none();
  const Solution at = moved ? at_coefficients(s, kw["coefficients"]) : Solution();
  ParameterizationResult r;
  {
    py::gil_scoped_release release;
    r = parameterize(moved ? at : s, v, f, options);
  }
  if (!r.report.ok()) raise(r.report);
  return to_dict(r);
}

}  // namespace

void bind_parameterization(py::module_& m) {
  py::object solution = m.attr("Solution");
  solution.attr("parameterize") = py::cpp_function(
      &parameterize_py, py::name("parameterize"), py::is_method(solution),
      py::sibling(py::getattr(solution, "parameterize", py::none())), py::arg("V"), py::arg("F"),
      "parameterize(V, F, *, weights='cotangent', cotangent_floor=0.01, uv_margin=0.004, "
      "relax=True, relax_theta=0.1, relax_iterations=1000, coefficients=None) -> dict. The "
      "polycube mesh of this solution for the mesh (V, F) it was solved on, or for the polycube "
      "at shape-space `coefficients` (the sliders); `relax` lowers the distortion of the "
      "bijective map, relax_theta is its energy's area weight:\n"
      "  V (V',3) positions on the polycube, local frame (rows < len(V): the input's vertices)\n"
      "  F (F',3) triangles; face_patch (F',) and parent_face (F',) input triangle of each\n"
      "  V_mesh (V',3) the same vertices on the input mesh (split midpoints appended)\n"
      "  uv (3F',2) per-corner UVs, corner i of triangle f at row 3f+i, islands in [0,1]^2\n"
      "  inverted, degenerate (0 on success), split_vertices, initial_folds (P,),\n"
      "  untangled_patches, dirichlet_mean/max, area_ratio_mean/max, time_ms.\n"
      "Raises PolycubeError when the polycube is invalid or a patch stays folded.");
}

}  // namespace polycube::python
