# stratum::dem — 2D disks, contacts (linear, flat joint, smooth joint), walls, integration, genesis.
# Sources are globbed so that a new model file (dem/src/models/<keyword>.cpp) needs no edit here.
file(GLOB_RECURSE STRATUM_DEM_SOURCES CONFIGURE_DEPENDS src/*.cpp)
add_library(stratum_dem ${STRATUM_DEM_SOURCES})
add_library(stratum::dem ALIAS stratum_dem)
target_include_directories(stratum_dem PUBLIC include)
target_link_libraries(stratum_dem PUBLIC Eigen3::Eigen OpenMP::OpenMP_CXX PRIVATE stratum_warnings)
