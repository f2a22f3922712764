# shapetrack::eval — runs scenarios through trackers, scores them against exact truth,
# Monte-Carlo batches and the run-folder writers. Depends on sim and tracker (one way).
file(GLOB EVAL_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cc)
add_library(shapetrack_eval STATIC ${EVAL_SOURCES})
add_library(shapetrack::eval ALIAS shapetrack_eval)
target_include_directories(shapetrack_eval PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
# OpenSSL (libssl-dev): SHA-256 of scenario files and batch identities (mc.json, run files).
find_package(OpenSSL REQUIRED COMPONENTS Crypto)
target_link_libraries(shapetrack_eval
  PUBLIC shapetrack::tracker shapetrack::io nlohmann_json::nlohmann_json Threads::Threads
  PRIVATE Boost::headers OpenSSL::Crypto)
# Sweep files (scenario_sweep.cc) are YAML, read with config's located front end.
if(TARGET shapetrack_config)
  target_link_libraries(shapetrack_eval PRIVATE shapetrack::config yaml-cpp)
endif()
if(TARGET shapetrack_sim)
  target_link_libraries(shapetrack_eval PUBLIC shapetrack::sim)
endif()
shapetrack_warnings(shapetrack_eval)
# Boost 1.74's distance of a linestring to a polygon trips GCC 12's -Wmaybe-uninitialized
# (disjoint/linear_areal.hpp 'p', filled by point_on_border), as in sim/.
if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
  set_source_files_properties(src/collision.cc PROPERTIES COMPILE_OPTIONS -Wno-maybe-uninitialized)
endif()
