# One test executable per area (tests/<area>/<component>_test.cpp), one Catch2 main for all.
find_package(Catch2 2.13 REQUIRED)
include(Catch)

add_library(victor_test_main STATIC main.cpp)
target_link_libraries(victor_test_main PUBLIC Catch2::Catch2 victor::victor)
target_compile_definitions(victor_test_main PUBLIC
  VICTOR_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  VICTOR_FIXTURES_DIR="${CMAKE_CURRENT_SOURCE_DIR}/fixtures"
  VICTOR_SHARED_DIR="${PROJECT_SOURCE_DIR}/../shared")
target_include_directories(victor_test_main PUBLIC "${PROJECT_SOURCE_DIR}/examples" "${CMAKE_CURRENT_SOURCE_DIR}")

# victor_test_area(<area> [LIBRARIES libs...] [TOOLS tools...]) builds victor-tests-<area> from
# tests/<area>/*_test.cpp; each command-line tool it runs is built first and named by a definition,
# e.g. victor-task as VICTOR_TASK_CLI.
function(victor_test_area area)
  cmake_parse_arguments(ARG "" "" "LIBRARIES;TOOLS" ${ARGN})
  file(GLOB sources CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/${area}/*_test.cpp")
  if(NOT sources)
    return()
  endif()
  add_executable(victor-tests-${area} ${sources})
  target_link_libraries(victor-tests-${area} PRIVATE victor_test_main ${ARG_LIBRARIES})
  foreach(cli IN LISTS ARG_TOOLS)
    if(TARGET ${cli})
      string(REPLACE "victor-" "" name "${cli}")
      string(TOUPPER "${name}" name)
      target_compile_definitions(victor-tests-${area} PRIVATE VICTOR_${name}_CLI="$<TARGET_FILE:${cli}>")
      add_dependencies(victor-tests-${area} ${cli})
    endif()
  endforeach()
  # --warn NoTests: a test whose name the discovery cannot pass back to Catch2 (a ';' splits it in two) selects
  # nothing and fails, where Catch2 would pass it without running a thing.
  catch_discover_tests(victor-tests-${area} TEST_PREFIX "${area}: " EXTRA_ARGS --warn NoTests PROPERTIES TIMEOUT 600)
endfunction()

victor_test_area(core TOOLS victor-task)
victor_test_area(clip TOOLS victor-clip)
victor_test_area(toyworld LIBRARIES victor_toyworld TOOLS victor-toyworld)
victor_test_area(learn LIBRARIES victor_toyworld TOOLS victor-toyworld)
victor_test_area(rl LIBRARIES victor_toyworld victor_rl TOOLS victor-toyworld)

include(packaging.cmake)
include(headers.cmake)
