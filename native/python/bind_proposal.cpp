#include "common.h"

#include "polycube/proposal.h"

namespace polycube::python {

namespace {

py::dict propose(const py::object& V, const py::object& F, const py::object& locked_seams,
                 const py::object& detail_arg, const py::object& rotation, const py::object& straighten_arcs,
                 const py::object& max_rounds_arg, const py::object& attempts_arg, const py::object& check_map,
                 const py::object& parallel, const py::object& progress) {
  const double detail = arg<double>(detail_arg, "detail");
  const int max_rounds = arg<int>(max_rounds_arg, "max_rounds");
  const int attempts = arg<int>(attempts_arg, "attempts");
  const auto v = to_matrix<RowMatrixX3d>(V, "V");
  const auto f = to_matrix<RowMatrixX3i>(F, "F");
  ProposalOptions o;
  if (!locked_seams.is_none()) o.locked_seams = to_matrix<RowMatrixX2i>(locked_seams, "locked_seams");
  if (!(detail >= 0.0 && detail <= 1.0)) throw py::value_error("detail must be in [0, 1]");
  if (max_rounds < 0) throw py::value_error("max_rounds must be >= 0");
  if (attempts < 1) throw py::value_error("attempts must be >= 1");
  o.attempts.max_attempts = attempts;
  o.attempts.check_map = arg<bool>(check_map, "check_map");
  if (!arg<bool>(parallel, "parallel")) o.attempts.parallel = 1;
  if (!rotation.is_none()) {
    const auto R = to_matrix<RowMatrixX3d>(rotation, "rotation");
    if (R.rows() != 3) throw py::value_error("rotation must have shape (3, 3)");
    o.rotation = Eigen::Matrix3d(R);
  }
  o.detail = detail;
  o.arcs.straighten = arg<bool>(straighten_arcs, "straighten_arcs");
  o.repair.max_rounds = max_rounds;
  const Proposal p = with_progress(progress, [&](const Progress& watch) {
    o.attempts.progress = watch;
    return propose_layout(v, f, o);
  });
  py::dict d;
  d["seams"] = py::array_t<int>(py::cast(p.seams));
  d["labels"] = py::cast(p.labels);
  d["face_chart"] = py::cast(p.face_chart);
  d["charts"] = p.charts;
  d["corners"] = p.corners;
  d["rotation"] = py::cast(Eigen::Matrix3d(p.rotation));
  d["repairs"] = p.repairs;
  d["time_ms"] = p.time_ms;
  d["valid"] = p.valid;
  d["errors"] = error_list(p.report);
  d["embeds"] = p.embeds;
  d["embedding_errors"] = error_list(p.embedding_report);
  d["maps"] = p.maps;
  d["map_errors"] = error_list(p.map_report);
  py::list handles;
  for (const std::vector<int>& faces : p.small_handles) handles.append(py::array_t<int>(py::cast(faces)));
  d["small_handles"] = handles;
  d["fill_area"] = p.fill_area;
  d["attempts"] = p.attempts;
  py::list log;
  for (const ProposalAttempt& t : p.attempt_log) {
    using namespace py::literals;
    log.append(py::dict("detail"_a = t.detail, "rotation"_a = Eigen::Matrix3d(t.rotation), "charts"_a = t.charts,
                        "valid"_a = t.valid, "embeds"_a = t.embeds, "map_checked"_a = t.map_checked, "maps"_a = t.maps,
                        "stretch"_a = t.stretch, "ms"_a = t.ms));
  }
  d["attempt_log"] = log;
  d["detail"] = p.detail;
  d["reoriented"] = p.reoriented;
  return d;
}

py::dict fill_small_handles(const py::object& V, const py::object& F, const py::object& max_area_arg,
                            const py::object& seams, const py::object& progress) {
  const double max_area = arg<double>(max_area_arg, "max_area");
  const auto v = to_matrix<RowMatrixX3d>(V, "V");
  const auto f = to_matrix<RowMatrixX3i>(F, "F");
  const auto s = seams.is_none() ? RowMatrixX2i(0, 2) : to_matrix<RowMatrixX2i>(seams, "seams");
  if (!(max_area > 0.0 && max_area <= 1.0)) throw py::value_error("max_area must be in (0, 1]");
  if (s.size() && (s.minCoeff() < 0 || s.maxCoeff() >= v.rows()))
    throw py::value_error("seams refer to missing vertices");
  FillHandlesOptions o;
  o.max_area = max_area;
  const FilledMesh m = with_progress(progress, [&](const Progress& watch) {
    o.progress = watch;
    return polycube::fill_small_handles(v, f, o);
  });
  py::dict d;
  d["V"] = py::cast(m.V);
  d["F"] = py::cast(m.F);
  d["old_vertex"] = py::cast(m.old_vertex);
  d["seams"] = py::cast(kept_edges(m, s));
  d["filled"] = m.filled;
  d["errors"] = error_list(m.report);
  return d;
}

}  // namespace

void bind_proposal(py::module_& m) {
  m.def("propose", &propose, py::arg("V"), py::arg("F"), py::arg("locked_seams") = py::none(),
        py::arg("detail") = 0.5, py::arg("rotation") = py::none(),
        py::arg("straighten_arcs") = true, py::arg("max_rounds") = 200,
        py::arg("attempts") = ProposalOptions().attempts.max_attempts, py::arg("check_map") = true,
        py::arg("parallel") = true, py::arg("progress") = py::none(),
        "Propose a polycube layout graph for a closed mesh. V (n, 3) float, F (m, 3) int, "
        "locked_seams (k, 2) vertex pairs that must stay seams, detail 0..1 (more charts), "
        "rotation (3, 3) to label in (default: the most axis-aligned one), attempts: settings "
        "tried until the layout goes through (other details, turned frames), check_map: "
        "parameterize to check that, parallel: build the later attempts' layouts several at once "
        "(the same result as False, sooner), progress: callable(done, total) after each attempt and "
        "every 0.1 s while one runs; returning False cancels (polycube.Cancelled), what it raises "
        "cancels and is raised. Returns {seams (s, 2) int32, labels (m,) in 0..5 = "
        "2*axis + (normal along -axis), face_chart (m,), charts, corners, rotation (3, 3) used, "
        "detail used, attempts, attempt_log (per setting tried: detail, rotation, charts, "
        "valid, embeds, map_checked, maps, stretch, ms), repairs, time_ms, valid, errors, "
        "embeds, embedding_errors, maps, map_errors, small_handles (when it does not go "
        "through: faces of each handle that may be why, also named by a patch_with_handle in "
        "errors, embedding_errors or map_errors), fill_area (the max_area at which "
        "fill_small_handles fills exactly those; 0: none), reoriented (the triangles all faced "
        "inward: the proposal is of their reversal)}; never raises for bad geometry "
        "(errors lists it).");
  m.def("fill_small_handles", &fill_small_handles, py::arg("V"), py::arg("F"),
        py::arg("max_area") = FillHandlesOptions().max_area, py::kw_only(), py::arg("seams") = py::none(),
        py::arg("progress") = py::none(),
        "Mesh clean-up: cut each handle within a ball below max_area (fraction of the total "
        "area) along its shortest loop and cap both sides. seams (k,2): vertex pairs to carry "
        "over; progress: callable(done, total) once the handles are found and after each cut, "
        "returning False cancels (polycube.Cancelled). Returns {V, F, old_vertex (input id "
        "per vertex, -1 for cap centres), seams (those of the given still edges, in the new ids), "
        "filled (handles removed), errors (input not a closed manifold mesh)}.");
}

}  // namespace polycube::python
