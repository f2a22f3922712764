# Progress on stderr of `run`, `video` and `mc` (io/progress.h): the bar with ETA on a terminal
# (a pty from python3's pty module), none (run, video) or plain lines (mc) on a pipe.
if(NOT TARGET shapetrack)
  return()
endif()
if(NOT SHAPETRACK_PYTHON3)  # found in tests/CMakeLists.txt
  message(WARNING "python3 not found: the progress test is not registered")
  return()
endif()
add_test(NAME progress_cli_tty
  COMMAND ${SHAPETRACK_PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/test_progress_tty.py
          --shapetrack $<TARGET_FILE:shapetrack> --source ${PROJECT_SOURCE_DIR}
          --work ${PROJECT_BINARY_DIR}/test-artifacts/progress)
set_tests_properties(progress_cli_tty PROPERTIES LABELS unit TIMEOUT 300)
