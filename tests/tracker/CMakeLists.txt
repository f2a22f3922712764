file(GLOB sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cc)
shapetrack_test(tracker_tests SOURCES ${sources} LIBS shapetrack::tracker)
# test_weigh_simd.cc checks the private SIMD kernel against its scalar definition.
target_include_directories(tracker_tests PRIVATE ${PROJECT_SOURCE_DIR}/tracker/src)
