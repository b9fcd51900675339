# polycube_imported_library(<target> <library file> <include dir>): the UNKNOWN IMPORTED target
# the Find modules here define for a library found by hand, unless it exists already.

function(polycube_imported_library target library include_dir)
  if(NOT TARGET ${target})
    add_library(${target} UNKNOWN IMPORTED)
    set_target_properties(${target} PROPERTIES
      IMPORTED_LOCATION "${library}"
      INTERFACE_INCLUDE_DIRECTORIES "${include_dir}")
  endif()
endfunction()
