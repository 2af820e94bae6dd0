# Package configuration for find_package(victor CONFIG).
include("${CMAKE_CURRENT_LIST_DIR}/dependencies.cmake")
include("${CMAKE_CURRENT_LIST_DIR}/victorTargets.cmake")
