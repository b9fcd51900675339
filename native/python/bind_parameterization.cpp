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
      o.weights = second_of(value, "weights", "cotangent", "uniform") ? ParameterizationOptions::Weights::Uniform
                                                                      : ParameterizationOptions::Weights::Cotangent;
    } else if (k == "cotangent_floor") {
      o.cotangent_floor = positive_arg<double>(value, "cotangent_floor");
    } else if (k == "uv_margin") {
      o.uv.margin = arg<double>(value, "uv_margin");
      if (!(o.uv.margin >= 0 && o.uv.margin < 0.5)) throw py::value_error("uv_margin must be in [0, 0.5)");
    } else if (k == "relax") {
      o.relax.enabled = arg<bool>(value, "relax");
    } else if (k == "relax_theta") {
      o.relax.theta = arg<double>(value, "relax_theta");
      if (!(o.relax.theta >= 0 && o.relax.theta <= 1)) throw py::value_error("relax_theta must be in [0, 1]");
    } else if (k == "relax_iterations") {
      o.relax.iterations = non_negative_arg<int>(value, "relax_iterations");
    } else if (k != "coefficients") {
      throw py::type_error("parameterize() got an unexpected keyword argument '" + k + "'");
    }
  }
  return o;
}

// stats.h's figures, the arrays, and initial_folds per patch (the JSON has their sum).
py::dict to_dict(const ParameterizationResult& r) {
  const Parameterization& p = r.param;
  py::dict d = json_dict(parameterization_stats(r));
  d["V"] = p.V;
  d["F"] = p.F;
  d["face_patch"] = p.face_patch;
  d["parent_face"] = p.parent_face;
  d["V_mesh"] = p.V_mesh;
  d["uv"] = p.uv;
  d["initial_folds"] = p.initial_folds;
  d["time_ms"] = r.time_ms;
  return d;
}

py::dict parameterize_py(const Solution& s, const py::kwargs& kw) {
  const ParameterizationOptions options = parameterization_options(kw);
  const bool moved = kw.contains("coefficients") && !kw["coefficients"].is_none();
  const std::shared_ptr<Solution> at =
      moved ? at_coefficients(s, arg<Eigen::VectorXd>(kw["coefficients"], "coefficients", "a vector of numbers")) : nullptr;
  ParameterizationResult r;
  {
    py::gil_scoped_release release;
    r = parameterize(moved ? *at : s, options);
  }
  if (!r.report.ok()) raise(r.report);
  return to_dict(r);
}

}  // namespace

void bind_parameterization(py::module_& m) {
  py::object solution = m.attr("Solution");
  solution.attr("parameterize") = py::cpp_function(
      &parameterize_py, py::name("parameterize"), py::is_method(solution),
      py::sibling(py::getattr(solution, "parameterize", py::none())),
      "parameterize(*, weights='cotangent', cotangent_floor=0.01, uv_margin=0.004, relax=True, "
      "relax_theta=0.1, relax_iterations=1000, coefficients=None) -> dict. The polycube mesh of "
      "the mesh this solution was solved from, or of the polycube at shape-space `coefficients` "
      "(the sliders, as at()); `relax` lowers the distortion of the bijective map, relax_theta is "
      "its energy's area weight:\n"
      "  V (V',3) positions on the polycube, local frame (rows < len(V): the input's vertices)\n"
      "  F (F',3) triangles; face_patch (F',) and parent_face (F',) input triangle of each\n"
      "  V_mesh (V',3) the same vertices on the input mesh (split midpoints appended)\n"
      "  uv (3F',2) per-corner UVs, corner i of triangle f at row 3f+i, islands in [0,1]^2\n"
      "  initial_folds (P,) per patch, and the CLI JSON's figures: vertices, triangles, inverted,\n"
      "  degenerate (0 on success), split_vertices, untangled_patches, dirichlet_mean/max,\n"
      "  area_ratio_mean/max, time_ms.\n"
      "Raises PolycubeError when the polycube is invalid or a patch stays folded.");
}

}  // namespace polycube::python
