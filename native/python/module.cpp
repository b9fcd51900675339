// polycube: numpy in, numpy out. One bind_<stage>() per area; geometry lives in the core.
#include "common.h"

namespace polycube::python {

void bind_layout_graph(py::module_& m);
void bind_solve(py::module_& m);
void bind_proposal(py::module_& m);
void bind_parameterization(py::module_& m);
void bind_quad_mesh(py::module_& m);
void bind_hex_mesh(py::module_& m);
void bind_obj_io(py::module_& m);

namespace {
// Leaked on purpose: a static py::object would be destroyed after the interpreter.
py::object* error_type = nullptr;
}

py::dict error_dict(const Error& e) {
  using namespace py::literals;
  return py::dict("code"_a = error_code_name(e.code), "message"_a = e.message, "vertices"_a = e.vertices,
                  "edges"_a = e.edges, "faces"_a = e.faces, "patches"_a = e.patches, "arcs"_a = e.arcs);
}

py::list error_list(const Report& r) {
  py::list out;
  for (const Error& e : r.errors) out.append(error_dict(e));
  return out;
}

void raise(const Report& r) {
  const Error& first = r.errors.front();
  py::object exc = (*error_type)(first.message);
  exc.attr("code") = error_code_name(first.code);
  exc.attr("message") = first.message;
  exc.attr("errors") = error_list(r);
  exc.attr("omitted") = r.omitted;
  PyErr_SetObject(error_type->ptr(), exc.ptr());
  throw py::error_already_set();
}

RowMatrixX3d to_vertices(const py::handle& obj, const char* name) {
  RowMatrixX3d V = to_matrix<RowMatrixX3d>(obj, name);
  if (std::optional<Error> e = bad_vertices(V)) {
    e->message = std::string(name) + ": " + e->message;
    Report r;
    r.add(std::move(*e));
    raise(r);
  }
  return V;
}

}  // namespace polycube::python

void bind_random_polycube(pybind11::module_& m);

// polycube._core, re-exported by the package polycube (python/polycube/__init__.py). Its
// functions and types are bound under the name `polycube`, so what users see (reprs,
// tracebacks, signatures: polycube.Solution, polycube.Cancelled) stays as it was before the
// package.
PYBIND11_MODULE(_core, m) {
  using namespace polycube::python;
  const py::object own_name = m.attr("__name__");
  m.attr("__name__") = "polycube";
  m.doc() = "Polycube Shape Space: layout graph, coloring, shape space, embedding";
  m.attr("__version__") = "0.1.0";
  error_type = new py::object(py::reinterpret_steal<py::object>(
      PyErr_NewExceptionWithDoc("polycube.PolycubeError",
                                "Invalid input or infeasible constraints. Attributes: code, "
                                "message, errors (list of dicts), omitted.",
                                PyExc_ValueError, nullptr)));
  m.attr("PolycubeError") = *error_type;
  py::register_exception<polycube::Cancelled>(m, "Cancelled", PyExc_RuntimeError)
      .doc() = "A long call (propose, quad_mesh, hex_mesh) stopped by its progress callback.";
  bind_layout_graph(m);
  bind_solve(m);
  bind_proposal(m);
  bind_parameterization(m);
  bind_quad_mesh(m);
  bind_hex_mesh(m);
  bind_obj_io(m);
  bind_random_polycube(m);
  m.attr("__name__") = own_name;
}
