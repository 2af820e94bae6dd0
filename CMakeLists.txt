cmake_minimum_required(VERSION 3.25)
project(victor VERSION 0.1.0 DESCRIPTION "Hierarchical vision-instruction correlation rewards (VICtoR, ICLR 2025)" LANGUAGES CXX)

include(GNUInstallDirs)
include(cmake/dependencies.cmake)

# The library: header-only; its dependencies travel with the INTERFACE target.
add_library(victor INTERFACE)
add_library(victor::victor ALIAS victor)
target_compile_features(victor INTERFACE cxx_std_20)
target_include_directories(victor INTERFACE
  "$<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/include>"
  "$<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>")
target_link_libraries(victor INTERFACE ${VICTOR_DEPENDENCY_TARGETS})

if(PROJECT_IS_TOP_LEVEL)
  include(cmake/install-rules.cmake)
  include(cmake/build-flags.cmake)
  option(VICTOR_BUILD_TESTS "Build the test suite" ON)
  option(VICTOR_BUILD_EXAMPLES "Build the examples and command-line tools" ON)
  option(VICTOR_BUILD_BENCHMARKS "Build victor-bench" ON)
  if(VICTOR_BUILD_TESTS)
    enable_testing()
  endif()
  if(VICTOR_BUILD_EXAMPLES OR VICTOR_BUILD_TESTS)
    add_subdirectory(examples)
  endif()
  if(VICTOR_BUILD_TESTS)
    add_subdirectory(tests)
  endif()
  if(VICTOR_BUILD_BENCHMARKS)
    add_subdirectory(benchmarks)
  endif()
endif()
