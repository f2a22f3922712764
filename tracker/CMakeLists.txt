# shapetrack::tracker — the product: scans in, tracks with shapes out. Eigen only.
file(GLOB TRACKER_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cc)
add_library(shapetrack_tracker STATIC ${TRACKER_SOURCES})
add_library(shapetrack::tracker ALIAS shapetrack_tracker)
target_include_directories(shapetrack_tracker PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(shapetrack_tracker PUBLIC Eigen3::Eigen Threads::Threads)
shapetrack_warnings(shapetrack_tracker)
