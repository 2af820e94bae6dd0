# A project that uses victor the two ways users do: find_package on an installed copy, or
# add_subdirectory on a source tree (VICTOR_CONSUMER_MODE).
cmake_minimum_required(VERSION 3.25)
project(victor_consumer LANGUAGES CXX)
set(VICTOR_CONSUMER_MODE "find_package" CACHE STRING "find_package or add_subdirectory")
if(VICTOR_CONSUMER_MODE STREQUAL "find_package")
  find_package(victor 0.1 CONFIG REQUIRED)
else()
  add_subdirectory("${VICTOR_ROOT}" victor)
endif()
add_executable(consumer main.cpp)
target_link_libraries(consumer PRIVATE victor::victor)
