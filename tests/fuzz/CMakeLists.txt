# libFuzzer targets (issue 8). Built only with -DSHAPETRACK_FUZZ=ON and clang:
#   CC=clang CXX=clang++ cmake -S . -B build-fuzz -G Ninja -DSHAPETRACK_FUZZ=ON -DSHAPETRACK_SANITIZE=ON
#   cmake --build build-fuzz --target shapetrack_fuzzers
#   build-fuzz/bin/fuzz_scenario_loader -max_total_time=60 tests/fuzz/corpus/scenario_loader
# The libraries under test get coverage instrumentation (-fsanitize=fuzzer-no-link) plus
# ASan + UBSan; the fuzz executables link libFuzzer's main. Every corpus file is also replayed
# by a ctest (label `fuzz`), so a crash once found stays a regression test.
if(NOT SHAPETRACK_FUZZ)
  return()
endif()
if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "SHAPETRACK_FUZZ needs clang: CC=clang CXX=clang++ cmake ... -DSHAPETRACK_FUZZ=ON")
endif()

set(fuzz_sanitize -fsanitize=address,undefined -fno-sanitize-recover=undefined -fno-omit-frame-pointer)
foreach(lib tracker config io sim eval exec)
  if(TARGET shapetrack_${lib})
    target_compile_options(shapetrack_${lib} PRIVATE -fsanitize=fuzzer-no-link ${fuzz_sanitize})
    target_link_options(shapetrack_${lib} INTERFACE -fsanitize=address,undefined)
  endif()
endforeach()

add_custom_target(shapetrack_fuzzers)

# shapetrack_fuzzer(NAME SOURCE LIBS...): bin/NAME, corpus in corpus/<NAME without fuzz_>/.
function(shapetrack_fuzzer name source)
  foreach(lib ${ARGN})
    if(NOT TARGET ${lib})
      message(STATUS "fuzz: ${name} skipped (${lib} not built yet)")
      return()
    endif()
  endforeach()
  add_executable(${name} ${source})
  target_link_libraries(${name} PRIVATE ${ARGN})
  target_compile_options(${name} PRIVATE -fsanitize=fuzzer ${fuzz_sanitize})
  target_link_options(${name} PRIVATE -fsanitize=fuzzer,address,undefined)
  shapetrack_warnings(${name})
  add_dependencies(shapetrack_fuzzers ${name})
  string(REGEX REPLACE "^fuzz_" "" corpus ${name})
  # Replays every checked-in input once (no mutation): a regression test for past findings.
  add_test(NAME ${name}_corpus
           COMMAND ${name} -runs=0 ${CMAKE_CURRENT_SOURCE_DIR}/corpus/${corpus})
  set_tests_properties(${name}_corpus PROPERTIES LABELS "fuzz" TIMEOUT 300)
endfunction()

shapetrack_fuzzer(fuzz_scenario_loader fuzz_scenario_loader.cc shapetrack_sim)
shapetrack_fuzzer(fuzz_scans_csv fuzz_scans_csv.cc shapetrack_sim shapetrack_tracker)
shapetrack_fuzzer(fuzz_recorded_log fuzz_recorded_log.cc shapetrack_eval shapetrack_sim shapetrack_tracker)
shapetrack_fuzzer(fuzz_run_folder fuzz_run_folder.cc shapetrack_eval shapetrack_io shapetrack_tracker)
shapetrack_fuzzer(fuzz_tracker_config fuzz_tracker_config.cc shapetrack_sim shapetrack_config shapetrack_tracker)
# The process-tracker protocol's reply reader (exec/src/protocol.h, internal to exec).
shapetrack_fuzzer(fuzz_process_reply fuzz_process_reply.cc shapetrack_exec shapetrack_tracker nlohmann_json::nlohmann_json)
if(TARGET fuzz_process_reply)
  target_include_directories(fuzz_process_reply PRIVATE ${PROJECT_SOURCE_DIR}/exec/src)
endif()
shapetrack_fuzzer(fuzz_sweep_file fuzz_sweep_file.cc shapetrack_eval shapetrack_sim shapetrack_tracker)
