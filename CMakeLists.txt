cmake_minimum_required(VERSION 3.18)
# One version for the project, the wheel (pyproject.toml reads the same line) and the extension:
# the add-on manifest's, which Blender needs in that file.
file(STRINGS addon/blender_manifest.toml _manifest_version REGEX "^version *= *\"[0-9.]+\"$")
string(REGEX MATCH "[0-9.]+" POLYCUBE_VERSION "${_manifest_version}")
if(NOT POLYCUBE_VERSION)
  message(FATAL_ERROR "No version = \"X.Y.Z\" line in addon/blender_manifest.toml")
endif()
project(polycube_shape_space VERSION ${POLYCUBE_VERSION} LANGUAGES CXX)
list(APPEND CMAKE_MODULE_PATH "${CMAKE_CURRENT_SOURCE_DIR}/cmake")

# Build: native library, Python module (for the Python that runs Blender), CLI, tests, benchmarks.
# -DPOLYCUBE_PYTHON=/path/to/venv/bin/python picks the interpreter; the module is refused for any
# other Python major.minor than POLYCUBE_PYTHON_VERSION (the bpy wheel's Python).
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()

option(POLYCUBE_BUILD_PYTHON "Build the pybind11 module" ON)
option(POLYCUBE_BUILD_TESTS "Build the GoogleTest suite" ON)
option(POLYCUBE_BUILD_BENCH "Build the Google Benchmark suite" ON)
set(POLYCUBE_PYTHON_VERSION "3.11" CACHE STRING "Python major.minor the module must be built for (bpy's)")

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(Threads REQUIRED)
find_package(TBB REQUIRED)

# SuiteSparse, ALGLIB and OpenSubdiv by the modules in cmake/ (Debian 12 ships no usable config).
find_package(SuiteSparse 5 REQUIRED)
find_package(ALGLIB 3 REQUIRED)
find_package(OpenSubdiv 3 REQUIRED)
# Boost.Graph's max-flow is header-only: no compiled Boost library is linked.
find_package(Boost 1.74 REQUIRED CONFIG)
find_package(nlohmann_json 3 REQUIRED)

file(GLOB POLYCUBE_SOURCES CONFIGURE_DEPENDS native/src/*.cpp native/src/detail/*.cpp
     native/src/proposal/*.cpp)
add_library(polycube_core STATIC ${POLYCUBE_SOURCES})
target_include_directories(polycube_core PUBLIC native/include PRIVATE native/src)
# nlohmann_json is public: polycube/stats.h includes it.
target_link_libraries(polycube_core
  PUBLIC Eigen3::Eigen Threads::Threads TBB::tbb nlohmann_json::nlohmann_json
  PRIVATE SuiteSparse::SPQR SuiteSparse::CHOLMOD ALGLIB::ALGLIB OpenSubdiv::osdCPU Boost::headers)
target_compile_options(polycube_core PRIVATE -Wall -Wextra)

# The CLI; `polycube batch` execs the Python batch runner (native/cli/batch.cpp).
add_executable(polycube native/cli/main.cpp native/cli/batch.cpp)
target_link_libraries(polycube PRIVATE polycube_core)

# The seeded generator of random polycubes with their truth, for the tests, the benchmarks and
# the Python module (the pytest and Blender tests generate through it); not in the CLI.
add_library(polycube_testing STATIC native/testing/random_polycube.cpp)
target_include_directories(polycube_testing PUBLIC native/testing/include PRIVATE native/src)
target_link_libraries(polycube_testing PUBLIC polycube_core)
target_compile_options(polycube_testing PRIVATE -Wall -Wextra)

if(POLYCUBE_BUILD_PYTHON)
  if(POLYCUBE_PYTHON)
    set(Python_EXECUTABLE "${POLYCUBE_PYTHON}")
  endif()
  find_package(Python COMPONENTS Interpreter Development.Module REQUIRED)
  if(NOT "${Python_VERSION_MAJOR}.${Python_VERSION_MINOR}" VERSION_EQUAL POLYCUBE_PYTHON_VERSION)
    message(FATAL_ERROR "The Python module must be built for Python ${POLYCUBE_PYTHON_VERSION} "
      "(the Python of the bpy module / Blender), but ${Python_EXECUTABLE} is "
      "${Python_VERSION}. Pass -DPOLYCUBE_PYTHON=<venv>/bin/python.")
  endif()
  execute_process(COMMAND "${Python_EXECUTABLE}" -m pybind11 --cmakedir
    OUTPUT_VARIABLE pybind11_DIR OUTPUT_STRIP_TRAILING_WHITESPACE RESULT_VARIABLE _pb_rc)
  if(NOT _pb_rc EQUAL 0)
    unset(pybind11_DIR)
  endif()
  find_package(pybind11 CONFIG REQUIRED)
  file(GLOB POLYCUBE_BINDINGS CONFIGURE_DEPENDS native/python/*.cpp)
  # The package `polycube`: the native core `polycube._core` and the Python of python/polycube
  # (__init__ re-exporting the core, batch/). build/python/polycube holds the core and links to
  # those sources, so build/python on sys.path imports it as the wheel does.
  pybind11_add_module(polycube_py MODULE ${POLYCUBE_BINDINGS})
  set_target_properties(polycube_py PROPERTIES OUTPUT_NAME _core
    LIBRARY_OUTPUT_DIRECTORY "${CMAKE_BINARY_DIR}/python/polycube")
  target_link_libraries(polycube_py PRIVATE polycube_core polycube_testing)
  # The module of the tree before the package; left beside it, it would shadow nothing but
  # confuse whoever looks.
  file(GLOB _old_module "${CMAKE_BINARY_DIR}/python/polycube.cpython-*.so")
  if(_old_module)
    file(REMOVE ${_old_module})
  endif()
  file(GLOB_RECURSE POLYCUBE_PY CONFIGURE_DEPENDS RELATIVE "${CMAKE_CURRENT_SOURCE_DIR}/python"
       "${CMAKE_CURRENT_SOURCE_DIR}/python/polycube/*.py")
  foreach(_py ${POLYCUBE_PY})
    get_filename_component(_dir "${CMAKE_BINARY_DIR}/python/${_py}" DIRECTORY)
    file(MAKE_DIRECTORY "${_dir}")
    file(CREATE_LINK "${CMAKE_CURRENT_SOURCE_DIR}/python/${_py}" "${CMAKE_BINARY_DIR}/python/${_py}"
         SYMBOLIC)
  endforeach()
  # `polycube batch` runs polycube.batch with this Python unless POLYCUBE_PYTHON says otherwise.
  target_compile_definitions(polycube PRIVATE POLYCUBE_BATCH_PYTHON="${Python_EXECUTABLE}")
  # The wheel (pyproject.toml, scikit-build-core) installs this component only; a plain
  # `cmake --install` skips it.
  install(TARGETS polycube_py LIBRARY DESTINATION polycube COMPONENT python EXCLUDE_FROM_ALL)
  install(DIRECTORY python/polycube/ DESTINATION polycube COMPONENT python EXCLUDE_FROM_ALL
          FILES_MATCHING PATTERN "*.py" PATTERN "__pycache__" EXCLUDE)
endif()

# Real test meshes: the closed models of Debian's libcgal-demo, extracted once at configure time
# into build/cgal/data/meshes (C++ tests: POLYCUBE_CGAL_DIR; Python tests find them there).
set(POLYCUBE_CGAL_ARCHIVE /usr/share/doc/libcgal-demo/data.tar.gz CACHE FILEPATH "libcgal-demo's data")
set(POLYCUBE_CGAL_DIR ${CMAKE_BINARY_DIR}/cgal/data/meshes)
if(EXISTS ${POLYCUBE_CGAL_ARCHIVE} AND NOT EXISTS ${POLYCUBE_CGAL_DIR}/fandisk.off)
  file(ARCHIVE_EXTRACT INPUT ${POLYCUBE_CGAL_ARCHIVE} DESTINATION ${CMAKE_BINARY_DIR}/cgal
       PATTERNS "data/meshes/*.off")
endif()

if(POLYCUBE_BUILD_TESTS)
  find_package(GTest REQUIRED)
  enable_testing()
  file(GLOB POLYCUBE_TESTS CONFIGURE_DEPENDS tests/native/*_test.cpp)
  add_executable(polycube_tests ${POLYCUBE_TESTS})
  target_include_directories(polycube_tests PRIVATE tests/native native/src)
  target_link_libraries(polycube_tests PRIVATE polycube_core polycube_testing GTest::gtest_main)
  target_compile_definitions(polycube_tests PRIVATE POLYCUBE_CGAL_DIR="${POLYCUBE_CGAL_DIR}")
  include(GoogleTest)
  # Tiers: `ctest -L unit` is the fast loop (generated meshes); `real` runs the libcgal-demo
  # meshes (suites named *Cgal); `slow` the generated cases of 10 s and more. CI runs all.
  set(_slow "FillHandles.FineMeshesLoseTheHandlesOfCoarseOnes:ParameterizationLarge.PatchOf100KTriangles:QuadUntangle.FoldsSeveralQuadsWideOpenInAPlane:RandomPolycube.DeformationKeepsTrianglesValid")
  gtest_discover_tests(polycube_tests DISCOVERY_TIMEOUT 60 TEST_FILTER "-*Cgal*.*:${_slow}"
                       PROPERTIES LABELS unit)
  gtest_discover_tests(polycube_tests DISCOVERY_TIMEOUT 60 TEST_FILTER "${_slow}"
                       PROPERTIES LABELS slow)
  gtest_discover_tests(polycube_tests DISCOVERY_TIMEOUT 60 TEST_FILTER "*Cgal*.*"
                       PROPERTIES LABELS real)
endif()

if(POLYCUBE_BUILD_BENCH)
  find_package(benchmark REQUIRED)
  file(GLOB POLYCUBE_BENCH CONFIGURE_DEPENDS bench/*_bench.cpp)
  if(POLYCUBE_BENCH)
    add_executable(polycube_bench ${POLYCUBE_BENCH})
    target_link_libraries(polycube_bench PRIVATE polycube_core polycube_testing benchmark::benchmark_main)
  endif()
endif()
