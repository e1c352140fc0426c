# The `stratum` driver: CLI, case files, scenarios, VTK/HDF5 output. It composes the three libraries.
# Everything but main.cpp goes into stratum_driver so that tests/driver can link the same code.
find_package(PkgConfig REQUIRED)
# Debian's hdf5.pc points at the OpenMPI flavour (pulled in by VTK); the issue asks for serial HDF5.
pkg_check_modules(HDF5_SERIAL REQUIRED IMPORTED_TARGET hdf5-serial)
find_package(VTK 9 REQUIRED COMPONENTS CommonCore CommonDataModel IOXML)
find_package(tomlplusplus 3 REQUIRED)
find_package(CLI11 2 REQUIRED CONFIG)

file(GLOB STRATUM_DRIVER_SOURCES CONFIGURE_DEPENDS *.cpp)
list(REMOVE_ITEM STRATUM_DRIVER_SOURCES "${CMAKE_CURRENT_SOURCE_DIR}/main.cpp")
add_library(stratum_driver STATIC ${STRATUM_DRIVER_SOURCES})
target_include_directories(stratum_driver PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_compile_definitions(stratum_driver PUBLIC STRATUM_VERSION="${PROJECT_VERSION}"
                           STRATUM_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
target_link_libraries(stratum_driver PUBLIC stratum::dem stratum::continuum stratum::coupling
                      PkgConfig::HDF5_SERIAL ${VTK_LIBRARIES} tomlplusplus::tomlplusplus
                      PRIVATE stratum_warnings)
target_link_libraries(stratum_driver PUBLIC CLI11::CLI11)
# MPI only in mpi_context.cpp (the one file that includes <mpi.h>); PRIVATE keeps its include path
# away from the other sources, and the static library still passes the link on.
if(STRATUM_WITH_MPI)
  target_link_libraries(stratum_driver PRIVATE MPI::MPI_CXX)
  target_compile_definitions(stratum_driver PRIVATE STRATUM_WITH_MPI=1)
endif()

# The code version (code_version.hpp): regenerated at every build, rewritten only when it changes.
set(STRATUM_CODE_VERSION_HEADER "${CMAKE_CURRENT_BINARY_DIR}/generated/stratum_code_version.h")
add_custom_target(stratum_code_version
                  COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${PROJECT_SOURCE_DIR}
                          -DVERSION=${PROJECT_VERSION} -DOUT=${STRATUM_CODE_VERSION_HEADER}
                          -P ${PROJECT_SOURCE_DIR}/cmake/code_version.cmake
                  BYPRODUCTS ${STRATUM_CODE_VERSION_HEADER}
                  COMMENT "Stratum code version"
                  VERBATIM)
add_dependencies(stratum_driver stratum_code_version)
target_include_directories(stratum_driver PRIVATE ${CMAKE_CURRENT_BINARY_DIR}/generated)

add_executable(stratum main.cpp)
target_link_libraries(stratum PRIVATE stratum_driver stratum_warnings)
vtk_module_autoinit(TARGETS stratum_driver stratum MODULES ${VTK_LIBRARIES})
