# The toy kinematic world (issue: toy world). Placeholder target until the world lands.
add_library(victor_toyworld INTERFACE)
target_link_libraries(victor_toyworld INTERFACE victor::victor)
