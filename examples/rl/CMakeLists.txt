# Policy learning with VICtoR rewards in the toy world (issue 5): plotting, PPO, the baselines'
# reward models, and the `experiment` and `demo` subcommands of victor-toyworld.
add_library(victor_rl INTERFACE)
target_include_directories(victor_rl INTERFACE "${CMAKE_CURRENT_SOURCE_DIR}")
target_link_libraries(victor_rl INTERFACE victor_toyworld victor::victor)

# `experiment` and `demo` are victor-toyworld subcommands (examples/toy_world/cli/) built on this folder.
target_link_libraries(victor-toyworld PRIVATE victor_rl)
