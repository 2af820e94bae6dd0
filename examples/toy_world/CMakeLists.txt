# The toy kinematic world (issue: toy world): the victor_toyworld library (world, renderer, experts,
# dataset writer and reader, adapters to victor::Observation) and the victor-toyworld command, whose
# subcommands are the cli/*.cpp files (see cli/commands.hpp).
add_library(victor_toyworld STATIC
  world.cpp render.cpp tasks.cpp experts.cpp dataset.cpp dataset_writer.cpp observation.cpp contact_sheet.cpp)
# cli/ holds args.hpp and commands.hpp, which subcommands built in other folders (examples/rl) include.
target_include_directories(victor_toyworld PUBLIC "${CMAKE_CURRENT_SOURCE_DIR}" "${CMAKE_CURRENT_SOURCE_DIR}/cli")
target_link_libraries(victor_toyworld PUBLIC victor::victor)

file(GLOB victor_toyworld_cli CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/cli/*.cpp")
add_executable(victor-toyworld ${victor_toyworld_cli})
target_link_libraries(victor-toyworld PRIVATE victor_toyworld)
