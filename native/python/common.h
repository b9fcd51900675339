// Glue shared by the bind_*.cpp files: numpy conversion with shape checks, errors as dicts.
#pragma once

#include "polycube/progress.h"
#include "polycube/solve.h"
#include "polycube/stats.h"

#include <pybind11/eigen.h>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <limits>
#include <optional>
#include <type_traits>

namespace polycube::python {

namespace py = pybind11;

// Indices: an integer array only (forcecast truncated 1.7 to 1) whose values fit in int (it
// wrapped k + 2^32 to k); an empty array of any type is no rows.
template <class Matrix>
Matrix to_index_matrix(const py::handle& obj, const char* name) {
  constexpr int cols = Matrix::ColsAtCompileTime;
  py::array any = py::array::ensure(obj);
  if (!any) throw py::value_error(std::string(name) + " must be an integer array");
  if (any.size() == 0 && (any.ndim() == 1 || (any.ndim() == 2 && any.shape(1) == cols)))
    return Matrix(0, cols);
  const char kind = any.dtype().kind();
  if (kind != 'i' && kind != 'u')
    throw py::type_error(std::string(name) + " must be an integer array, not " +
                         std::string(py::str(any.dtype())));
  auto arr = py::array_t<long long, py::array::c_style | py::array::forcecast>::ensure(any);
  if (!(arr.ndim() == 2 && arr.shape(1) == cols))
    throw py::value_error(std::string(name) + " must have shape (n, " + std::to_string(cols) + ")");
  const long long* p = arr.data();
  const Eigen::Index rows = arr.shape(0);
  Matrix out(rows, cols);
  for (Eigen::Index k = 0; k < rows * cols; ++k) {
    if (p[k] < std::numeric_limits<int>::min() || p[k] > std::numeric_limits<int>::max())
      throw py::value_error(std::string(name) + " holds an index beyond 32 bits: " + std::to_string(p[k]));
    out.data()[k] = int(p[k]);
  }
  return out;
}

// Copies an (n, cols) numpy array after checking its shape; ValueError names the argument.
template <class Matrix>
Matrix to_matrix(const py::handle& obj, const char* name) {
  using Scalar = typename Matrix::Scalar;
  constexpr int cols = Matrix::ColsAtCompileTime;
  if constexpr (std::is_integral_v<Scalar>) return to_index_matrix<Matrix>(obj, name);
  auto arr = py::array_t<Scalar, py::array::c_style | py::array::forcecast>::ensure(obj);
  if (!arr) throw py::value_error(std::string(name) + " must be a numeric array");
  if (!(arr.ndim() == 2 && arr.shape(1) == cols) && !(arr.ndim() == 1 && arr.shape(0) == 0))
    throw py::value_error(std::string(name) + " must have shape (n, " + std::to_string(cols) + ")");
  const Eigen::Index rows = arr.ndim() == 2 ? arr.shape(0) : 0;
  return Eigen::Map<const Matrix>(arr.data(), rows, cols);
}

// to_matrix for vertex positions, raising polycube.PolycubeError (non_finite_coordinate, naming
// the vertices) for NaN or infinite coordinates. Call with the GIL held.
RowMatrixX3d to_vertices(const py::handle& obj, const char* name);

// f() with the core's file errors (std::runtime_error naming the file and line) raised as
// ValueError.
template <class F>
auto file_errors_as_value_error(F&& f) -> decltype(f()) {
  try {
    return f();
  } catch (const std::runtime_error& e) {
    throw py::value_error(e.what());
  }
}

// The core's statistics (stats.h) as a dict: the CLI's JSON keys, for the result dicts.
py::dict json_dict(const Json& j);
py::dict error_dict(const Error& e);
py::list error_list(const Report& r);
// The embedding keywords of solve() (energy, min_length, lengths, separations, frame, ...);
// TypeError for an unknown one. Call with the GIL held.
EmbeddingOptions embedding_options(const py::kwargs& kw);
// polycube.solve() with the keywords, for the module-level meshers (quad_mesh, hex_mesh), which
// solve once and mesh that Solution; solve_ms its wall time. Call with the GIL held.
struct Solved {
  std::shared_ptr<Solution> solution;
  double solve_ms = 0;
};
Solved solved(const py::module_& m, const py::object& V, const py::object& F, const py::object& seams,
              const py::kwargs& kw);
// {each step's ms, "total": their sum}; with solve_ms, "solve" first and counted in the total.
py::dict mesher_times(const std::map<std::string, double>& steps, std::optional<double> solve_ms = {});
// The solution moved along its shape space to `coefficients` (the sliders): the offsets, polycube
// and validity there, the same input. ValueError for the wrong number of coefficients.
std::shared_ptr<Solution> at_coefficients(const Solution& s, const Eigen::VectorXd& coefficients);
// Raises polycube.PolycubeError for the first error, carrying all of them.
[[noreturn]] void raise(const Report& r);

// f(progress) with the GIL released, `progress` the Python callable(done, total) (or None) as
// the core's Progress: called with the GIL, returning False cancels (polycube.Cancelled), and
// what it raises cancels too and is raised instead.
template <class F>
auto with_progress(const py::object& callback, F&& f) -> decltype(f(std::declval<const Progress&>())) {
  std::optional<py::error_already_set> raised;
  Progress progress;
  if (!callback.is_none())
    progress = [&](int done, int total) -> bool {
      py::gil_scoped_acquire gil;
      if (raised) return false;
      try {
        return callback(done, total).ptr() != Py_False;
      } catch (py::error_already_set& e) {
        raised = std::move(e);
        return false;
      }
    };
  try {
    py::gil_scoped_release release;
    return f(progress);
  } catch (const Cancelled&) {
    if (raised) throw std::move(*raised);
    throw;
  }
}

}  // namespace polycube::python
