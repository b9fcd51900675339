# FindSuiteSparse: SuiteSparseQR and CHOLMOD. SuiteSparse 5 (Debian 12) ships no CMake config.
#
# Imported targets: SuiteSparse::SPQR (links CHOLMOD), SuiteSparse::CHOLMOD (links Config),
# SuiteSparse::Config. Sets SuiteSparse_FOUND, SuiteSparse_VERSION, SuiteSparse_INCLUDE_DIR.

find_path(SuiteSparse_INCLUDE_DIR SuiteSparseQR.hpp PATH_SUFFIXES suitesparse)
find_library(SuiteSparse_SPQR_LIBRARY spqr)
find_library(SuiteSparse_CHOLMOD_LIBRARY cholmod)
find_library(SuiteSparse_Config_LIBRARY suitesparseconfig)
mark_as_advanced(SuiteSparse_INCLUDE_DIR SuiteSparse_SPQR_LIBRARY SuiteSparse_CHOLMOD_LIBRARY
                 SuiteSparse_Config_LIBRARY)

if(SuiteSparse_INCLUDE_DIR AND EXISTS "${SuiteSparse_INCLUDE_DIR}/SuiteSparse_config.h")
  file(STRINGS "${SuiteSparse_INCLUDE_DIR}/SuiteSparse_config.h" _ss_version
       REGEX "^#define SUITESPARSE_(MAIN|SUB|SUBSUB)_VERSION +[0-9]+")
  string(REGEX REPLACE ".*MAIN_VERSION +([0-9]+).*SUB_VERSION +([0-9]+).*SUBSUB_VERSION +([0-9]+).*"
         "\\1.\\2.\\3" SuiteSparse_VERSION "${_ss_version}")
  unset(_ss_version)
endif()

include(FindPackageHandleStandardArgs)
include(${CMAKE_CURRENT_LIST_DIR}/ImportedLibrary.cmake)
find_package_handle_standard_args(SuiteSparse
  REQUIRED_VARS SuiteSparse_SPQR_LIBRARY SuiteSparse_CHOLMOD_LIBRARY SuiteSparse_Config_LIBRARY
                SuiteSparse_INCLUDE_DIR
  VERSION_VAR SuiteSparse_VERSION)

if(SuiteSparse_FOUND)
  foreach(_ss Config CHOLMOD SPQR)
    polycube_imported_library(SuiteSparse::${_ss} "${SuiteSparse_${_ss}_LIBRARY}" "${SuiteSparse_INCLUDE_DIR}")
  endforeach()
  unset(_ss)
  set_property(TARGET SuiteSparse::CHOLMOD PROPERTY INTERFACE_LINK_LIBRARIES SuiteSparse::Config)
  set_property(TARGET SuiteSparse::SPQR PROPERTY INTERFACE_LINK_LIBRARIES SuiteSparse::CHOLMOD)
endif()
