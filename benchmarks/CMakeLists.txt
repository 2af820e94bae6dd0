# victor-bench: Google Benchmark, one source per area (benchmarks/*_bench.cpp).
find_package(benchmark REQUIRED)
file(GLOB sources CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/*_bench.cpp")
if(sources)
  add_executable(victor-bench ${sources})
  target_link_libraries(victor-bench PRIVATE victor::victor benchmark::benchmark_main)
endif()
