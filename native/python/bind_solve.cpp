#include "common.h"

#include "polycube/solve.h"
#include "polycube/stats.h"

#include <chrono>

namespace polycube::python {

EmbeddingOptions embedding_options(const py::kwargs& kw) {
  EmbeddingOptions o;
  for (const auto& [key, value] : kw) {
    const std::string k = py::str(key);
    if (k == "energy") {
      o.energy = second_of(value, "energy", "planes", "nodes") ? EmbeddingOptions::Energy::NodePositions
                                                               : EmbeddingOptions::Energy::PatchPlanes;
    } else if (k == "min_length") {
      o.min_length = positive_arg<double>(value, "min_length");
    } else if (k == "sign_tolerance") {
      o.sign_tolerance = non_negative_arg<double>(value, "sign_tolerance");
    } else if (k == "length_floor") {
      o.length_floor = non_negative_arg<double>(value, "length_floor");
    } else if (k == "lengths") {
      for (const auto& t : arg<std::vector<std::pair<int, double>>>(value, "lengths", "a list of (arc, length) pairs"))
        o.lengths.push_back({t.first, t.second});
    } else if (k == "separations") {
      for (const auto& t : arg<std::vector<std::tuple<int, int, double>>>(value, "separations",
                                                                          "a list of (patch, patch, gap) triples"))
        o.separations.push_back({std::get<0>(t), std::get<1>(t), std::get<2>(t)});
    } else if (k == "target_offsets") {
      if (!value.is_none()) o.target_offsets = arg<Eigen::VectorXd>(value, "target_offsets", "a vector of numbers");
    } else if (k == "frame") {
      if (value.is_none()) continue;
      if (!py::isinstance<py::dict>(value) || !value.contains("rotation") || !value.contains("scale") ||
          !value.contains("translation"))
        throw py::type_error("frame must be a dict of rotation, scale and translation, not " + type_name(value));
      const auto d = value.cast<py::dict>();
      Frame f;
      f.rotation = arg<Eigen::Matrix3d>(d["rotation"], "frame['rotation']", "a 3 by 3 matrix");
      f.scale = arg<double>(d["scale"], "frame['scale']");
      f.translation = arg<Eigen::Vector3d>(d["translation"], "frame['translation']", "3 numbers");
      o.frame = f;
    } else if (k == "permutation") {
      if (!value.is_none()) o.permutation = arg<std::array<int, 3>>(value, "permutation", "3 axis indices");
    } else if (k == "fit_rotation") {
      o.fit_rotation = arg<bool>(value, "fit_rotation");
    } else if (k == "try_permutations") {
      o.try_permutations = arg<bool>(value, "try_permutations");
    } else if (k == "max_rounds") {
      o.max_rounds = arg<int>(value, "max_rounds");
    } else {
      throw py::type_error("solve() got an unexpected keyword argument '" + k + "'");
    }
  }
  return o;
}

py::dict json_dict(const Json& j) { return py::module_::import("json").attr("loads")(j.dump()); }

Solved solved(const py::module_& m, const py::object& V, const py::object& F, const py::object& seams,
              const py::kwargs& kw) {
  Solved out;
  const auto start = std::chrono::steady_clock::now();
  out.solution = m.attr("solve")(V, F, seams, **kw).cast<std::shared_ptr<Solution>>();
  out.solve_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
  return out;
}

py::dict mesher_times(const std::map<std::string, double>& steps, std::optional<double> solve_ms) {
  py::dict time;
  double total = 0;
  if (solve_ms) time["solve"] = *solve_ms, total = *solve_ms;
  for (const auto& [step, ms] : steps) time[py::str(step)] = ms, total += ms;
  time["total"] = total;
  return time;
}

std::shared_ptr<Solution> at_coefficients(const Solution& s, const Eigen::VectorXd& coefficients) {
  if (coefficients.size() != s.embedding.space.dimension())
    throw py::value_error("coefficients must have length " + std::to_string(s.embedding.space.dimension()));
  auto moved = std::make_shared<Solution>(s);
  moved->embedding.offsets = s.embedding.space.offsets(s.embedding.offsets, coefficients);
  moved->polycube = build_polycube(moved->graph, moved->embedding.space, moved->embedding.offsets);
  moved->validity = check_validity(moved->graph, moved->embedding.space, moved->embedding.offsets,
                                   moved->embedding.validity);
  return moved;
}

namespace {

Eigen::VectorXi to_vector(const std::vector<int>& v) {
  return Eigen::Map<const Eigen::VectorXi>(v.data(), Eigen::Index(v.size()));
}

Eigen::VectorXd checked_coefficients(const Solution& s, const Eigen::VectorXd& c) {
  if (c.size() != s.embedding.space.dimension())
    throw py::value_error("coefficients must have length " + std::to_string(s.embedding.space.dimension()));
  return c;
}

py::dict validity_dict(const Validity& v) {
  py::dict d;
  d["valid"] = v.valid;
  d["zero_arcs"] = v.zero_arcs;
  d["touching_faces"] = v.touching_faces;
  d["bad_faces"] = v.bad_faces;
  d["errors"] = error_list(v.report);
  return d;
}

std::shared_ptr<Solution> solve_py(const py::object& V, const py::object& F,
                                   const py::object& seams, const py::kwargs& kw) {
  const auto v = to_matrix<RowMatrixX3d>(V, "V");
  const auto f = to_matrix<RowMatrixX3i>(F, "F");
  const auto s = to_matrix<RowMatrixX2i>(seams, "seams");
  SolveOptions options;
  options.embedding = embedding_options(kw);
  auto sol = std::make_shared<Solution>();
  {
    py::gil_scoped_release release;
    *sol = solve(v, f, s, options);
  }
  if (!sol->ok()) raise(sol->report);
  return sol;
}

}  // namespace

void bind_solve(py::module_& m) {
  using S = Solution;
  py::class_<S, std::shared_ptr<S>>(m, "Solution",
                                    "The optimal polycube of a seam graph. It keeps the mesh, seams and "
                                    "options it was solved from: parameterize(), quad_mesh() and "
                                    "hex_mesh() take only their own options.")
      .def_property_readonly("nodes", [](const S& s) { return s.graph.num_nodes(); })
      .def_property_readonly("arcs", [](const S& s) { return s.graph.num_arcs(); })
      .def_property_readonly("patches", [](const S& s) { return s.graph.num_patches(); })
      .def_property_readonly("genus", [](const S& s) { return s.graph.genus; })
      .def_property_readonly("reoriented", [](const S& s) { return s.graph.reoriented; },
                             "The triangles all faced inward: everything is of their reversal.")
      .def_property_readonly("inner_loops", [](const S& s) { return s.graph.inner_loops; })
      .def_property_readonly("dimension", [](const S& s) { return s.embedding.space.dimension(); })
      .def_property_readonly("energy", [](const S& s) { return s.embedding.energy; })
      .def_property_readonly("valid", [](const S& s) { return s.validity.valid; })
      .def_property_readonly("rotation", [](const S& s) { return s.embedding.frame.rotation; })
      .def_property_readonly("scale", [](const S& s) { return s.embedding.frame.scale; })
      .def_property_readonly("translation", [](const S& s) { return s.embedding.frame.translation; })
      .def_property_readonly("permutation", [](const S& s) { return s.embedding.permutation; })
      .def_property_readonly("frame_matrix", [](const S& s) { return s.embedding.frame.matrix(); },
                             "(4,4) the frame as a matrix on column vectors: local polycube -> mesh")
      .def("to_local", [](const S& s, const py::object& V) { return s.embedding.frame.to_local(to_vertices(V, "V")); },
           py::arg("V"), "(n,3) mesh positions -> (n,3) the polycube's local frame (the inverse of frame_matrix)")
      .def_property_readonly("node_positions", [](const S& s) { return s.polycube.nodes; })
      .def_property_readonly("node_patch", [](const S& s) { return s.embedding.space.node_patch; })
      .def_property_readonly("node_vertices", [](const S& s) { return to_vector(s.graph.nodes); })
      .def_property_readonly("offsets", [](const S& s) { return s.embedding.offsets; })
      .def_property_readonly("targets", [](const S& s) { return s.embedding.targets; })
      .def_property_readonly("patch_axis", [](const S& s) { return to_vector(s.embedding.coloring.patch_axis); })
      .def_property_readonly("patch_sign", [](const S& s) {
        Eigen::VectorXi out(s.polycube.faces.size());
        for (size_t p = 0; p < s.polycube.faces.size(); ++p) out[p] = s.polycube.faces[p].sign;
        return out;
      })
      .def_property_readonly("arc_nodes", [](const S& s) {
        RowMatrixX2i out(s.graph.num_arcs(), 2);
        for (int a = 0; a < s.graph.num_arcs(); ++a) out.row(a) << s.graph.arcs[a].u, s.graph.arcs[a].v;
        return out;
      })
      .def_property_readonly("arc_patches", [](const S& s) {
        RowMatrixX2i out(s.graph.num_arcs(), 2);
        for (int a = 0; a < s.graph.num_arcs(); ++a) out.row(a) << s.graph.arcs[a].left, s.graph.arcs[a].right;
        return out;
      })
      .def_property_readonly("arc_axis", [](const S& s) { return to_vector(s.embedding.coloring.arc_axis); })
      .def_property_readonly("arc_lengths", [](const S& s) { return s.polycube.arc_lengths; })
      .def_property_readonly("arc_vertices", [](const S& s) {
        py::list out;
        for (const Arc& a : s.graph.arcs) out.append(to_vector(a.vertices));
        return out;
      })
      .def_property_readonly("face_patch", [](const S& s) { return s.graph.face_patch; })
      .def_property_readonly("polygons", [](const S& s) {
        py::list out;
        for (const PolycubeFace& f : s.polycube.faces)
          for (const auto& poly : f.polygons) out.append(to_vector(poly));
        return out;
      })
      .def_property_readonly("polygon_patch", [](const S& s) {
        std::vector<int> out;
        for (const PolycubeFace& f : s.polycube.faces) out.insert(out.end(), f.polygons.size(), f.patch);
        return to_vector(out);
      })
      .def_property_readonly("free_patches", [](const S& s) { return to_vector(s.embedding.space.free_patches); })
      .def_property_readonly("curvature", [](const S& s) { return to_vector(s.polycube.curvature); })
      .def_property_readonly("predetermined", [](const S& s) { return to_vector(s.polycube.predetermined); })
      .def_property_readonly("separations_added", [](const S& s) {
        std::vector<std::tuple<int, int, double>> out;
        for (const Difference& d : s.embedding.separations_added) out.emplace_back(d.i, d.j, d.lower);
        return out;
      })
      .def_property_readonly("arcs_turned", [](const S& s) { return s.embedding.arcs_turned; })
      .def_property_readonly("zero_arcs", [](const S& s) { return to_vector(s.validity.zero_arcs); })
      .def_property_readonly("touching_faces", [](const S& s) { return s.validity.touching_faces; })
      .def_property_readonly("errors", [](const S& s) { return error_list(s.validity.report); })
      .def_property_readonly("time_ms", [](const S& s) { return s.time_ms; })
      .def("evaluate", [](const S& s, const Eigen::VectorXd& c) {
        return s.embedding.space.evaluate(s.embedding.offsets, checked_coefficients(s, c));
      }, py::arg("coefficients"), "(D,) coefficients -> (N,3) local node positions")
      .def("offsets_for", [](const S& s, const Eigen::VectorXd& c) {
        return s.embedding.space.offsets(s.embedding.offsets, checked_coefficients(s, c));
      }, py::arg("coefficients"))
      .def("arc_lengths_for", [](const S& s, const Eigen::VectorXd& c) {
        const ShapeSpace& sp = s.embedding.space;
        return sp.arc_lengths(s.graph, sp.offsets(s.embedding.offsets, checked_coefficients(s, c)));
      }, py::arg("coefficients"))
      .def("check", [](const S& s, const Eigen::VectorXd& c, double min_length) {
        const ShapeSpace& sp = s.embedding.space;
        const Eigen::VectorXd o = sp.offsets(s.embedding.offsets, checked_coefficients(s, c));
        ValidityOptions vo = s.embedding.validity;  // its feature minimums, capped by min_length
        vo.min_length = min_length;
        return validity_dict(check_validity(s.graph, sp, o, vo));
      }, py::arg("coefficients"), py::arg("min_length") = 0.01,
         "Validity of the polycube at these coefficients: {valid, zero_arcs, touching_faces, bad_faces, errors}")
      .def("at", &at_coefficients, py::arg("coefficients"),
           "The solution moved along its shape space to (D,) coefficients (the sliders): offsets, "
           "polycube and validity there, the same mesh and constraints, for parameterize, "
           "quad_mesh and hex_mesh.")
      .def("to_dict", [](const S& s) { return json_dict(solution_stats(s)); });

  m.def("solve", &solve_py, py::arg("V"), py::arg("F"), py::arg("seams"),
        "solve(V, F, seams, *, energy='planes', min_length=0.01, lengths=[(arc, L)], "
        "separations=[(i, j, lower)], target_offsets=None, frame=None, permutation=None, "
        "fit_rotation=True, try_permutations=True, max_rounds=16, sign_tolerance=0.02, length_floor=0.3) -> Solution. "
        "Raises "
        "PolycubeError for an invalid graph or infeasible constraints.");
}

}  // namespace polycube::python
