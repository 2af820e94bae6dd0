# victor-bench: Google Benchmark, one source per area (benchmarks/*_bench.cpp).
find_package(benchmark REQUIRED)
file(GLOB sources CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/*_bench.cpp")
add_executable(victor-bench ${sources})
target_include_directories(victor-bench PRIVATE "${PROJECT_SOURCE_DIR}/examples")
target_link_libraries(victor-bench PRIVATE victor::victor victor_toyworld benchmark::benchmark_main)
