# Policy learning with VICtoR rewards in the toy world (issue 5): plotting, PPO, the baselines'
# reward models, and the `experiment` and `demo` subcommands of victor-toyworld.
add_library(victor_rl INTERFACE)
target_include_directories(victor_rl INTERFACE "${CMAKE_CURRENT_SOURCE_DIR}")
target_link_libraries(victor_rl INTERFACE victor_toyworld victor::victor)

# The rl tests need these headers and run victor-toyworld; tests/ is configured after examples/,
# so link once it exists.
function(victor_rl_link_tests)
  if(TARGET victor-tests-rl)
    target_link_libraries(victor-tests-rl PRIVATE victor_rl)
    add_dependencies(victor-tests-rl victor-toyworld)
    target_compile_definitions(victor-tests-rl PRIVATE VICTOR_TOYWORLD_EXE="$<TARGET_FILE:victor-toyworld>")
  endif()
endfunction()
cmake_language(DEFER DIRECTORY "${PROJECT_SOURCE_DIR}" CALL victor_rl_link_tests)

# `experiment` and `demo` are victor-toyworld subcommands (examples/toy_world/cli/) built on this folder.
target_link_libraries(victor-toyworld PRIVATE victor_rl)
