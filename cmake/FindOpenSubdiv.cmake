# FindOpenSubdiv: OpenSubdiv's CPU library. Debian 12's OpenSubdivConfig.cmake names static
# libraries the package does not ship, so this module is used instead of it.
#
# Imported target: OpenSubdiv::osdCPU. Sets OpenSubdiv_FOUND, OpenSubdiv_VERSION,
# OpenSubdiv_INCLUDE_DIR.

find_path(OpenSubdiv_INCLUDE_DIR opensubdiv/far/topologyRefiner.h)
find_library(OpenSubdiv_osdCPU_LIBRARY osdCPU)
mark_as_advanced(OpenSubdiv_INCLUDE_DIR OpenSubdiv_osdCPU_LIBRARY)

if(OpenSubdiv_INCLUDE_DIR AND EXISTS "${OpenSubdiv_INCLUDE_DIR}/opensubdiv/version.h")
  file(STRINGS "${OpenSubdiv_INCLUDE_DIR}/opensubdiv/version.h" _osd_version
       REGEX "^#define OPENSUBDIV_VERSION_(MAJOR|MINOR|PATCH) +[0-9]+")
  string(REGEX REPLACE ".*MAJOR +([0-9]+).*MINOR +([0-9]+).*PATCH +([0-9]+).*" "\\1.\\2.\\3"
         OpenSubdiv_VERSION "${_osd_version}")
  unset(_osd_version)
endif()

include(FindPackageHandleStandardArgs)
include(${CMAKE_CURRENT_LIST_DIR}/ImportedLibrary.cmake)
find_package_handle_standard_args(OpenSubdiv
  REQUIRED_VARS OpenSubdiv_osdCPU_LIBRARY OpenSubdiv_INCLUDE_DIR
  VERSION_VAR OpenSubdiv_VERSION)

if(OpenSubdiv_FOUND)
  polycube_imported_library(OpenSubdiv::osdCPU "${OpenSubdiv_osdCPU_LIBRARY}" "${OpenSubdiv_INCLUDE_DIR}")
endif()
