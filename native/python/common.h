// Glue shared by the bind_*.cpp files: numpy conversion with shape checks, errors as dicts.
#pragma once

#include "polycube/progress.h"
#include "polycube/solve.h"
#include "polycube/stats.h"

#include <pybind11/eigen.h>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <atomic>
#include <limits>
#include <memory>
#include <optional>
#include <type_traits>

namespace polycube::python {

namespace py = pybind11;

// The name of value's type, for messages ("str", "NoneType").
inline std::string type_name(const py::handle& value) {
  return py::str(py::type::handle_of(value).attr("__name__"));
}

// An argument as T, or TypeError / ValueError naming it and what it must be ("size must be a
// number, not str"), where pybind11 would say "Unable to cast Python instance to C++ type '?'".
// Numbers: int and float (numpy's too), not bool; integers: no float, and within T's range;
// bool: True or False (numpy's too); strings: str.
template <class T>
T arg(const py::handle& value, const char* name) {
  const auto refuse = [&](const char* what) {
    return py::type_error(std::string(name) + " must be " + what + ", not " + type_name(value));
  };
  if constexpr (std::is_same_v<T, bool>) {
    py::detail::make_caster<bool> caster;
    if (!caster.load(value, false)) throw refuse("True or False");
    return py::detail::cast_op<bool>(caster);
  } else if constexpr (std::is_integral_v<T>) {
    if (PyBool_Check(value.ptr()) || PyFloat_Check(value.ptr())) throw refuse("an integer");
    PyObject* index = PyNumber_Index(value.ptr());
    if (!index) {
      PyErr_Clear();
      throw refuse("an integer");
    }
    int overflow = 0;
    const long long x = PyLong_AsLongLongAndOverflow(index, &overflow);
    Py_DECREF(index);
    if (overflow || x < std::numeric_limits<T>::min() || x > std::numeric_limits<T>::max())
      throw py::value_error(std::string(name) + " must be an integer in [" +
                            std::to_string(std::numeric_limits<T>::min()) + ", " +
                            std::to_string(std::numeric_limits<T>::max()) + "], not " +
                            std::string(py::repr(value)));
    return T(x);
  } else if constexpr (std::is_floating_point_v<T>) {
    if (PyBool_Check(value.ptr()) || PyUnicode_Check(value.ptr()) || PyBytes_Check(value.ptr()))
      throw refuse("a number");
    const double x = PyFloat_AsDouble(value.ptr());
    if (x == -1.0 && PyErr_Occurred()) {
      PyErr_Clear();
      throw refuse("a number");
    }
    return T(x);
  } else {
    static_assert(std::is_same_v<T, std::string>, "arg<T>(value, name, what) for other types");
    if (!PyUnicode_Check(value.ptr())) throw refuse("a string");
    return value.cast<std::string>();
  }
}

// Anything else pybind11 converts (sequences of tuples, vectors), described by `what`.
template <class T>
T arg(const py::handle& value, const char* name, const char* what) {
  try {
    return value.cast<T>();
  } catch (const py::cast_error&) {
    throw py::type_error(std::string(name) + " must be " + what + ", not " + type_name(value));
  }
}

// arg<T>, then ValueError "<name> must be positive" unless it is > 0 (NaN is not).
template <class T>
T positive_arg(const py::handle& value, const char* name) {
  const T x = arg<T>(value, name);
  if (!(x > 0)) throw py::value_error(std::string(name) + " must be positive");
  return x;
}

// arg<T>, then ValueError "<name> must be >= 0" unless it is (NaN is not).
template <class T>
T non_negative_arg(const py::handle& value, const char* name) {
  const T x = arg<T>(value, name);
  if (!(x >= 0)) throw py::value_error(std::string(name) + " must be >= 0");
  return x;
}

// A string argument that names one of two choices: false for `first`, true for `second`;
// ValueError "<name> must be '<first>' or '<second>'" for anything else.
inline bool second_of(const py::handle& value, const char* name, const char* first, const char* second) {
  const std::string word = arg<std::string>(value, name);
  if (word != first && word != second)
    throw py::value_error(std::string(name) + " must be '" + first + "' or '" + second + "'");
  return word == second;
}

// A file path: str or os.PathLike (pathlib.Path), as its text.
inline std::string path_arg(const py::handle& value, const char* name) {
  PyObject* text = PyOS_FSPath(value.ptr());
  if (!text) {
    PyErr_Clear();
    throw py::type_error(std::string(name) + " must be a path (str or os.PathLike), not " + type_name(value));
  }
  py::object path = py::reinterpret_steal<py::object>(text);
  if (!PyUnicode_Check(path.ptr())) throw py::type_error(std::string(name) + " must be a str path, not bytes");
  return path.cast<std::string>();
}

// Indices: an integer array only (forcecast truncated 1.7 to 1) whose values fit in int (it
// wrapped k + 2^32 to k); an empty array of any type is no rows.
template <class Matrix>
Matrix to_index_matrix(const py::handle& obj, const char* name) {
  constexpr int cols = Matrix::ColsAtCompileTime;
  py::array any = py::array::ensure(obj);
  if (!any) throw py::type_error(std::string(name) + " must be an integer array, not " + type_name(obj));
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
  // Real numbers only: forcecast would drop a complex part, and parse nothing of strings.
  py::array any = py::array::ensure(obj);
  const char kind = any ? any.dtype().kind() : 'O';
  if (!any || (any.size() > 0 && kind != 'f' && kind != 'i' && kind != 'u'))
    throw py::type_error(std::string(name) + " must be an array of real numbers, not " +
                         (any && kind != 'O' ? std::string(py::str(any.dtype())) + " values" : type_name(obj)));
  auto arr = py::array_t<Scalar, py::array::c_style | py::array::forcecast>::ensure(any);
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
// the core's Progress: called with the GIL (on the calling thread: Heartbeat reports there),
// returning False cancels (polycube.Cancelled), and what it raises cancels too and is raised
// instead. The state is shared, not referenced, and closed on return: a report after it would
// touch no Python.
template <class F>
auto with_progress(const py::object& callback, F&& f) -> decltype(f(std::declval<const Progress&>())) {
  if (!callback.is_none() && !PyCallable_Check(callback.ptr()))
    throw py::type_error("progress must be callable(done, total) or None, not " + type_name(callback));
  struct State {
    PyObject* callback;  // borrowed: the caller holds it for the call
    std::atomic<bool> stop{false}, closed{false};
    std::optional<py::error_already_set> raised;  // set and read with the GIL
  };
  const auto state = std::make_shared<State>();
  state->callback = callback.ptr();
  Progress progress;
  if (!callback.is_none())
    progress = [state](int done, int total) -> bool {
      if (state->closed || state->stop) return false;
      py::gil_scoped_acquire gil;
      try {
        const bool go = py::handle(state->callback)(done, total).ptr() != Py_False;
        state->stop = !go;
        return go;
      } catch (py::error_already_set& e) {
        state->raised = std::move(e);
        state->stop = true;
        return false;
      }
    };
  struct Close {
    State& state;
    ~Close() { state.closed = true; }
  } close{*state};
  try {
    py::gil_scoped_release release;
    return f(progress);
  } catch (const Cancelled&) {
    if (state->raised) throw std::move(*state->raised);
    throw;
  }
}

// A mesher's result, mesher(options) run with `progress` as the options' progress (the GIL
// released); polycube.PolycubeError when its report has errors.
template <class Options, class Mesher>
auto run_mesher(const Options& options, const py::object& progress, Mesher&& mesher) {
  auto r = with_progress(progress, [&](const Progress& watch) {
    Options with = options;
    with.progress = watch;
    return mesher(with);
  });
  if (!r.report.ok()) raise(r.report);
  return r;
}

}  // namespace polycube::python
