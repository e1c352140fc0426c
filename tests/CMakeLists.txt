# One doctest executable per test file. A file declares its ctest labels in its first lines:
#   // ctest-labels: model verification
# Labels (../shared/STYLE.md): smoke unit model verification integration slow stability robustness.
# The default run (tools/test.sh) excludes `slow`.
find_package(doctest REQUIRED)
add_library(stratum_doctest_main OBJECT doctest_main.cpp)
target_link_libraries(stratum_doctest_main PUBLIC doctest::doctest)

file(GLOB_RECURSE STRATUM_TEST_SOURCES CONFIGURE_DEPENDS */test_*.cpp)
foreach(src IN LISTS STRATUM_TEST_SOURCES)
  get_filename_component(name "${src}" NAME_WE)
  get_filename_component(dir "${src}" DIRECTORY)
  get_filename_component(group "${dir}" NAME)
  set(target "${group}_${name}")
  add_executable(${target} "${src}" $<TARGET_OBJECTS:stratum_doctest_main>)
  # A library's own tests link only that library, so a half-edited file elsewhere cannot break them.
  if(group STREQUAL "dem")
    set(libs stratum::dem)
  elseif(group STREQUAL "continuum")
    set(libs stratum::continuum SuiteSparse::CHOLMOD)
  elseif(group STREQUAL "coupling")
    set(libs stratum::coupling)
  else()
    set(libs stratum_driver SuiteSparse::CHOLMOD)
  endif()
  target_link_libraries(${target} PRIVATE doctest::doctest ${libs} stratum_warnings)
  target_compile_definitions(${target} PRIVATE
    STRATUM_SHARED_DIR="${PROJECT_SOURCE_DIR}/../shared"
    STRATUM_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    STRATUM_BINARY="$<TARGET_FILE:stratum>")
  if(NOT group STREQUAL "dem" AND NOT group STREQUAL "continuum" AND NOT group STREQUAL "coupling")
    add_dependencies(${target} stratum)
  endif()
  list(APPEND STRATUM_TEST_TARGETS ${target})
  file(STRINGS "${src}" label_line REGEX "^// ctest-labels:" LIMIT_COUNT 1)
  string(REGEX REPLACE "^// ctest-labels:[ ]*" "" labels "${label_line}")
  separate_arguments(labels)
  if(NOT labels)
    set(labels unit)
  endif()
  add_test(NAME ${group}/${name} COMMAND ${target})
  set_tests_properties(${group}/${name} PROPERTIES LABELS "${group};${labels}"
                       WORKING_DIRECTORY "${CMAKE_CURRENT_BINARY_DIR}" TIMEOUT 1800)
  if("slow" IN_LIST labels) # the full tunnel cases take ~45 min in one test (docs/tunnel_validation.md §9)
    set_tests_properties(${group}/${name} PROPERTIES TIMEOUT 5400)
  endif()
endforeach()
vtk_module_autoinit(TARGETS ${STRATUM_TEST_TARGETS} MODULES ${VTK_LIBRARIES})
