# UMFPACK (SuiteSparse) has no CMake package or pkg-config file on Debian 12: it is found by hand
# and offered as the imported target dockmpc::umfpack (headers in include/suitesparse).
if(NOT TARGET dockmpc::umfpack)
  find_path(DOCKMPC_UMFPACK_INCLUDE_DIR umfpack.h PATH_SUFFIXES suitesparse REQUIRED)
  foreach(component umfpack cholmod amd colamd suitesparseconfig)
    find_library(DOCKMPC_${component}_LIBRARY ${component} REQUIRED)
    list(APPEND DOCKMPC_UMFPACK_LIBRARIES ${DOCKMPC_${component}_LIBRARY})
  endforeach()
  add_library(dockmpc::umfpack INTERFACE IMPORTED)
  set_target_properties(dockmpc::umfpack PROPERTIES
    INTERFACE_INCLUDE_DIRECTORIES "${DOCKMPC_UMFPACK_INCLUDE_DIR}"
    INTERFACE_LINK_LIBRARIES "${DOCKMPC_UMFPACK_LIBRARIES}")
endif()
