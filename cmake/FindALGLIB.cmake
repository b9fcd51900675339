# FindALGLIB: the ALGLIB C++ library. Debian's ALGLIBConfig.cmake sets variables only, no target.
#
# Imported target: ALGLIB::ALGLIB. Sets ALGLIB_FOUND, ALGLIB_VERSION, ALGLIB_INCLUDE_DIR.

find_path(ALGLIB_INCLUDE_DIR optimization.h PATH_SUFFIXES libalglib)
find_library(ALGLIB_LIBRARY alglib)
mark_as_advanced(ALGLIB_INCLUDE_DIR ALGLIB_LIBRARY)

if(ALGLIB_INCLUDE_DIR AND EXISTS "${ALGLIB_INCLUDE_DIR}/ap.h")
  # The version is only in the banner comment of every header: "ALGLIB 3.19.0 (source code ...".
  file(STRINGS "${ALGLIB_INCLUDE_DIR}/ap.h" _alglib_banner REGEX "ALGLIB [0-9]+\\.[0-9]+" LIMIT_COUNT 1)
  string(REGEX MATCH "[0-9]+\\.[0-9]+(\\.[0-9]+)?" ALGLIB_VERSION "${_alglib_banner}")
  unset(_alglib_banner)
endif()

include(FindPackageHandleStandardArgs)
include(${CMAKE_CURRENT_LIST_DIR}/ImportedLibrary.cmake)
find_package_handle_standard_args(ALGLIB
  REQUIRED_VARS ALGLIB_LIBRARY ALGLIB_INCLUDE_DIR
  VERSION_VAR ALGLIB_VERSION)

if(ALGLIB_FOUND)
  polycube_imported_library(ALGLIB::ALGLIB "${ALGLIB_LIBRARY}" "${ALGLIB_INCLUDE_DIR}")
endif()
