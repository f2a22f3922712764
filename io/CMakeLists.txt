# shapetrack::io — the harness's file layer: whole-file reading, atomic writes, number
# formatting and CSV. Used by sim, eval, render and tools; the tracker does not need it.
file(GLOB IO_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cc)
add_library(shapetrack_io STATIC ${IO_SOURCES})
add_library(shapetrack::io ALIAS shapetrack_io)
target_include_directories(shapetrack_io PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
shapetrack_warnings(shapetrack_io)
