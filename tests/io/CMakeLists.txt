file(GLOB sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cc)
shapetrack_test(io_tests SOURCES ${sources} LIBS shapetrack::io)
