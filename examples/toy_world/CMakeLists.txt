# The toy kinematic world (issue: toy world): the victor_toyworld library (world, renderer, experts,
# dataset writer and reader, adapters to victor::Observation) and the victor-toyworld command.
add_library(victor_toyworld STATIC
  world.cpp render.cpp tasks.cpp experts.cpp)
target_include_directories(victor_toyworld PUBLIC "${CMAKE_CURRENT_SOURCE_DIR}")
target_link_libraries(victor_toyworld PUBLIC victor::victor)
