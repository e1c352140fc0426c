# FindCHOLMOD: SuiteSparse 5.12 (Debian 12) ships no CMake config, so locate CHOLMOD and the
# SuiteSparse libraries it depends on by hand.
# Provides the imported target SuiteSparse::CHOLMOD and CHOLMOD_FOUND, CHOLMOD_VERSION.
find_path(CHOLMOD_INCLUDE_DIR cholmod.h PATH_SUFFIXES suitesparse)
find_library(CHOLMOD_LIBRARY cholmod)
find_library(SUITESPARSE_CONFIG_LIBRARY suitesparseconfig)
find_library(AMD_LIBRARY amd)
find_library(CAMD_LIBRARY camd)
find_library(COLAMD_LIBRARY colamd)
find_library(CCOLAMD_LIBRARY ccolamd)

if(CHOLMOD_INCLUDE_DIR AND EXISTS "${CHOLMOD_INCLUDE_DIR}/cholmod.h")
  file(STRINGS "${CHOLMOD_INCLUDE_DIR}/cholmod.h" _cm_major REGEX "#define CHOLMOD_MAIN_VERSION")
  file(STRINGS "${CHOLMOD_INCLUDE_DIR}/cholmod.h" _cm_minor REGEX "#define CHOLMOD_SUB_VERSION")
  string(REGEX MATCH "[0-9]+" _cm_major "${_cm_major}")
  string(REGEX MATCH "[0-9]+" _cm_minor "${_cm_minor}")
  set(CHOLMOD_VERSION "${_cm_major}.${_cm_minor}")
endif()

include(FindPackageHandleStandardArgs)
find_package_handle_standard_args(CHOLMOD
  REQUIRED_VARS CHOLMOD_LIBRARY CHOLMOD_INCLUDE_DIR SUITESPARSE_CONFIG_LIBRARY AMD_LIBRARY
                COLAMD_LIBRARY
  VERSION_VAR CHOLMOD_VERSION)

if(CHOLMOD_FOUND AND NOT TARGET SuiteSparse::CHOLMOD)
  add_library(SuiteSparse::CHOLMOD UNKNOWN IMPORTED)
  set(_cm_deps ${AMD_LIBRARY} ${COLAMD_LIBRARY} ${SUITESPARSE_CONFIG_LIBRARY})
  if(CAMD_LIBRARY)
    list(APPEND _cm_deps ${CAMD_LIBRARY})
  endif()
  if(CCOLAMD_LIBRARY)
    list(APPEND _cm_deps ${CCOLAMD_LIBRARY})
  endif()
  set_target_properties(SuiteSparse::CHOLMOD PROPERTIES
    IMPORTED_LOCATION "${CHOLMOD_LIBRARY}"
    INTERFACE_INCLUDE_DIRECTORIES "${CHOLMOD_INCLUDE_DIR}"
    INTERFACE_LINK_LIBRARIES "${_cm_deps}")
endif()
mark_as_advanced(CHOLMOD_INCLUDE_DIR CHOLMOD_LIBRARY SUITESPARSE_CONFIG_LIBRARY AMD_LIBRARY
                 CAMD_LIBRARY COLAMD_LIBRARY CCOLAMD_LIBRARY)
