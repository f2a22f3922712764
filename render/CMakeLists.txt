# shapetrack::render — OSMesa canvas, scene frames, plots, video and HTML report. Draws from
# recorded run folders only (no Box2D). OSMesa is linked here and nowhere else.
file(GLOB RENDER_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cc)
add_library(shapetrack_render STATIC ${RENDER_SOURCES})
add_library(shapetrack::render ALIAS shapetrack_render)
target_include_directories(shapetrack_render PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)

# stb (header-only here: image.cc compiles the implementations, so libstb is not linked).
# Debian's libstb-dev ships stb.pc; find_path is the fallback for an stb without it.
pkg_check_modules(STB QUIET stb)
find_path(SHAPETRACK_STB_INCLUDE_DIR stb_truetype.h
  HINTS ${STB_INCLUDE_DIRS} PATH_SUFFIXES stb
  DOC "Folder with stb_truetype.h, stb_rect_pack.h and stb_image_write.h")
foreach(header stb_truetype.h stb_rect_pack.h stb_image_write.h)
  if(NOT SHAPETRACK_STB_INCLUDE_DIR OR NOT EXISTS ${SHAPETRACK_STB_INCLUDE_DIR}/${header})
    message(FATAL_ERROR "render: ${header} not found (stb). On Debian: apt-get install libstb-dev; "
      "elsewhere set -DSHAPETRACK_STB_INCLUDE_DIR=<folder with the stb headers>.")
  endif()
endforeach()
target_include_directories(shapetrack_render SYSTEM PRIVATE ${SHAPETRACK_STB_INCLUDE_DIR})

# The text font: DejaVu Sans and Sans Bold, looked up in <prefix>/share/fonts of the system
# prefixes (Debian: /usr/share/fonts/truetype/dejavu). The found paths are CanvasOptions'
# default font_path / bold_font_path (render/src/canvas.cc).
set(font_dirs)
foreach(prefix ${CMAKE_SYSTEM_PREFIX_PATH})
  string(REGEX REPLACE "/$" "" prefix "${prefix}")
  list(APPEND font_dirs ${prefix}/share/fonts)
endforeach()
list(REMOVE_DUPLICATES font_dirs)
string(JOIN ", " font_dirs_text ${font_dirs})
find_file(SHAPETRACK_FONT_REGULAR DejaVuSans.ttf PATHS ${font_dirs}
  PATH_SUFFIXES truetype/dejavu dejavu TTF truetype NO_DEFAULT_PATH DOC "DejaVu Sans (TrueType)")
find_file(SHAPETRACK_FONT_BOLD DejaVuSans-Bold.ttf PATHS ${font_dirs}
  PATH_SUFFIXES truetype/dejavu dejavu TTF truetype NO_DEFAULT_PATH DOC "DejaVu Sans Bold (TrueType)")
foreach(font SHAPETRACK_FONT_REGULAR SHAPETRACK_FONT_BOLD)
  if(NOT ${font} OR NOT EXISTS "${${font}}")
    message(FATAL_ERROR "render: the DejaVu Sans font was not found under ${font_dirs_text} (${font}: ${${font}}). "
      "On Debian: apt-get install fonts-dejavu-core; elsewhere set -D${font}=<path of the .ttf>.")
  endif()
endforeach()
target_compile_definitions(shapetrack_render PRIVATE
  SHAPETRACK_FONT_REGULAR="${SHAPETRACK_FONT_REGULAR}" SHAPETRACK_FONT_BOLD="${SHAPETRACK_FONT_BOLD}")

find_package(ZLIB REQUIRED)  # the PNGs' deflate (zlib1g-dev)
target_link_libraries(shapetrack_render
  PUBLIC shapetrack::tracker shapetrack::io nlohmann_json::nlohmann_json
  PRIVATE PkgConfig::OSMESA ZLIB::ZLIB)
shapetrack_warnings(shapetrack_render)
