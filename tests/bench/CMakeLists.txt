# Benchmarks (Google Benchmark): not part of ctest's pass/fail. Run: build/native/tests/bench/tribo_bench
file(GLOB TRIBO_BENCH_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_executable(tribo_bench ${TRIBO_BENCH_SOURCES})
target_link_libraries(tribo_bench PRIVATE tribo_core benchmark::benchmark_main)
target_include_directories(tribo_bench PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
