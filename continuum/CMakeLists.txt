# stratum::continuum — FLAC-style explicit Lagrangian grid, TI elasticity, CHOLMOD static solve.
file(GLOB_RECURSE STRATUM_CONTINUUM_SOURCES CONFIGURE_DEPENDS src/*.cpp)
add_library(stratum_continuum ${STRATUM_CONTINUUM_SOURCES})
add_library(stratum::continuum ALIAS stratum_continuum)
target_include_directories(stratum_continuum PUBLIC include)
target_link_libraries(stratum_continuum PUBLIC Eigen3::Eigen OpenMP::OpenMP_CXX
                      PRIVATE SuiteSparse::CHOLMOD stratum_warnings)
