# shapetrack::render — OSMesa canvas, scene frames, plots, video and HTML report. Draws from
# recorded run folders only (no Box2D). OSMesa is linked here and nowhere else.
file(GLOB RENDER_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cc)
add_library(shapetrack_render STATIC ${RENDER_SOURCES})
add_library(shapetrack::render ALIAS shapetrack_render)
target_include_directories(shapetrack_render PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_include_directories(shapetrack_render SYSTEM PRIVATE /usr/include/stb)
target_link_libraries(shapetrack_render
  PUBLIC shapetrack::tracker shapetrack::io nlohmann_json::nlohmann_json
  PRIVATE PkgConfig::OSMESA)
target_compile_definitions(shapetrack_render PRIVATE
  SHAPETRACK_FONT_DIR="/usr/share/fonts/truetype/dejavu")
shapetrack_warnings(shapetrack_render)
