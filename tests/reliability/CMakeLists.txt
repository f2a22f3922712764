# Reliability tests (issue 8, docs/reliability.md).
#  reliability_unit_tests (label unit): tracker input robustness against the public tracker API,
#    eval::FolderLock between forked processes,
#    and a replay of the checked-in fuzz corpora through the fuzz properties — these also run
#    in the ASan + UBSan build of .ci/run.
#  reliability_cli_tests (label reliability): drive the real bin/shapetrack: bad inputs give
#    located messages and exit 2, same seed => same bytes (repeated runs, --jobs, grid threads),
#    a Monte-Carlo batch killed with SIGKILL resumes, one writer per output folder (eval's
#    FolderLock held by the test process or by a second shapetrack).
if(TARGET shapetrack_sim)
  shapetrack_test(reliability_unit_tests
    SOURCES test_tracker_inputs.cc test_fuzz_corpus.cc
    LIBS shapetrack::sim shapetrack::tracker)
  target_include_directories(reliability_unit_tests PRIVATE ${PROJECT_SOURCE_DIR}/tests/fuzz)
  if(TARGET shapetrack_eval)
    target_link_libraries(reliability_unit_tests PRIVATE shapetrack::eval)
    target_sources(reliability_unit_tests PRIVATE test_folder_lock.cc)
    target_compile_definitions(reliability_unit_tests PRIVATE SHAPETRACK_HAVE_EVAL=1)
  endif()
endif()

if(TARGET shapetrack AND TARGET shapetrack_sim)
  file(GLOB cli_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/test_cli_*.cc)
  shapetrack_test(reliability_cli_tests
    SOURCES cli.cc ${cli_sources}
    LIBS shapetrack::tracker shapetrack::eval nlohmann_json::nlohmann_json
    LABELS reliability)
  target_compile_definitions(reliability_cli_tests PRIVATE SHAPETRACK_BIN="$<TARGET_FILE:shapetrack>")
  add_dependencies(reliability_cli_tests shapetrack)
endif()

# A full disk: exit 1, the file named, nothing partial left (skipped without root/mount).
if(TARGET shapetrack)
  add_test(NAME reliability_cli_full_disk
           COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/full_disk_test.sh $<TARGET_FILE:shapetrack> ${PROJECT_SOURCE_DIR})
  set_tests_properties(reliability_cli_full_disk PROPERTIES LABELS reliability SKIP_RETURN_CODE 77 TIMEOUT 300)
endif()
