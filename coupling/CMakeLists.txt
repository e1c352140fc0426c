# stratum::coupling — particle/grid boundary data transfer through narrow views of both sides.
file(GLOB_RECURSE STRATUM_COUPLING_SOURCES CONFIGURE_DEPENDS src/*.cpp)
add_library(stratum_coupling ${STRATUM_COUPLING_SOURCES})
add_library(stratum::coupling ALIAS stratum_coupling)
target_include_directories(stratum_coupling PUBLIC include)
target_link_libraries(stratum_coupling PUBLIC stratum::dem stratum::continuum Eigen3::Eigen
                      PRIVATE stratum_warnings)
