# eval: metrics, statistics and Monte-Carlo bookkeeping (label unit); the paper's claims
# as accuracy tests (label accuracy, small N, fixed seeds).
if(TARGET shapetrack_eval)
  file(GLOB unit_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/test_*.cc)
  shapetrack_test(eval_tests SOURCES ${unit_sources} LIBS shapetrack::eval)
  file(GLOB accuracy_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/accuracy_*.cc)
  if(accuracy_sources AND TARGET shapetrack_sim)
    shapetrack_test(eval_accuracy_tests SOURCES ${accuracy_sources} LIBS shapetrack::eval LABELS accuracy)
  endif()
endif()
