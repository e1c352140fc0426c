cmake_minimum_required(VERSION 3.25)
project(stratum VERSION 0.1.0 LANGUAGES CXX)

# Stratum: 2D bonded-particle DEM of layered rock coupled to a transversely isotropic FD grid.
# Layout and rules: README.md, ../shared/STYLE.md. Dependencies are Debian 12 packages
# (tools/install_deps.sh); nothing is downloaded at configure time.

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
list(APPEND CMAKE_MODULE_PATH "${CMAKE_CURRENT_SOURCE_DIR}/cmake")

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(STRATUM_WERROR "Treat compiler warnings as errors" OFF)
option(STRATUM_BUILD_TESTS "Build the doctest suite" ON)

add_library(stratum_warnings INTERFACE)
target_compile_options(stratum_warnings INTERFACE -Wall -Wextra -Wpedantic -Wshadow
                                                  $<$<BOOL:${STRATUM_WERROR}>:-Werror>)

find_package(OpenMP REQUIRED COMPONENTS CXX)
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(CHOLMOD REQUIRED)
find_package(Threads REQUIRED)

add_subdirectory(dem)
add_subdirectory(continuum)
add_subdirectory(coupling)
add_subdirectory(tools/stratum)

if(STRATUM_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
