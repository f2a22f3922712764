# shapetrack::io — the harness's file layer: whole-file reading, atomic writes, number
# formatting, CSV, and the run-folder format (run_folder.h: one writer and one reader per file
# of docs/outputs.md). Used by sim, eval, render and tools; the tracker does not need it, but
# the run-folder records are made of tracker types (Scan, SensorInfo, Pose2), so io links it.
file(GLOB IO_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cc)
add_library(shapetrack_io STATIC ${IO_SOURCES})
add_library(shapetrack::io ALIAS shapetrack_io)
target_include_directories(shapetrack_io PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(shapetrack_io PUBLIC shapetrack::tracker nlohmann_json::nlohmann_json)
shapetrack_warnings(shapetrack_io)
