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

# The command-line tools the tests run, as VICTOR_TASK_CLI, VICTOR_TOYWORLD_CLI, VICTOR_CLIP_CLI.
set(victor_cli_targets victor-task victor-toyworld victor-clip)

# victor_test_area(<area> [LIBRARIES libs...]) builds victor-tests-<area> from tests/<area>/*_test.cpp.
function(victor_test_area area)
  cmake_parse_arguments(ARG "" "" "LIBRARIES" ${ARGN})
  file(GLOB sources CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/${area}/*_test.cpp")
  if(NOT sources)
    return()
  endif()
  add_executable(victor-tests-${area} ${sources})
  target_link_libraries(victor-tests-${area} PRIVATE victor_test_main ${ARG_LIBRARIES})
  foreach(cli IN LISTS victor_cli_targets)
    if(TARGET ${cli})
      string(REPLACE "victor-" "" name "${cli}")
      string(TOUPPER "${name}" name)
      target_compile_definitions(victor-tests-${area} PRIVATE VICTOR_${name}_CLI="$<TARGET_FILE:${cli}>")
      add_dependencies(victor-tests-${area} ${cli})
    endif()
  endforeach()
  catch_discover_tests(victor-tests-${area} TEST_PREFIX "${area}: " PROPERTIES TIMEOUT 600)
endfunction()

victor_test_area(core)
victor_test_area(clip)
victor_test_area(toyworld LIBRARIES victor_toyworld)
victor_test_area(learn LIBRARIES victor_toyworld)
victor_test_area(rl LIBRARIES victor_toyworld)

include(packaging.cmake)
