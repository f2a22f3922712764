# All benchmarks in one executable: build/bin/shapetrack-bench (Google Benchmark; --benchmark_format=json).
file(GLOB bench_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cc)
if(bench_sources)
  add_executable(shapetrack-bench ${bench_sources})
  target_link_libraries(shapetrack-bench PRIVATE benchmark::benchmark_main)
  foreach(lib tracker sim eval render)
    if(TARGET shapetrack_${lib})
      target_link_libraries(shapetrack-bench PRIVATE shapetrack_${lib})
    endif()
  endforeach()
  target_compile_definitions(shapetrack-bench PRIVATE SHAPETRACK_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  shapetrack_warnings(shapetrack-bench)
  # Smoke run of every benchmark (tiny time budget), so a broken benchmark fails the suite.
  add_test(NAME bench_smoke COMMAND shapetrack-bench --benchmark_min_time=0.001 --benchmark_filter=.
           WORKING_DIRECTORY ${PROJECT_BINARY_DIR})
  set_tests_properties(bench_smoke PROPERTIES LABELS "bench" TIMEOUT 600)
endif()
