# `cmake --install <build>` installs the tracker and nothing else of the project:
#   <prefix>/lib/libshapetrack_tracker.a
#   <prefix>/include/shapetrack/tracker/{core,grid,baselines,pipeline,common}/*.h
#   <prefix>/lib/cmake/shapetrack/shapetrack{Config,ConfigVersion,Targets*}.cmake
# so that another CMake project writes find_package(shapetrack) and links shapetrack::tracker
# (docs/tracker.md, "Using the tracker in your project"; tested by tests/install/).
include(CMakePackageConfigHelpers)

set(SHAPETRACK_INSTALL_CMAKEDIR ${CMAKE_INSTALL_LIBDIR}/cmake/shapetrack
    CACHE STRING "Where the shapetrack CMake package is installed (relative to the prefix)")

install(TARGETS shapetrack_tracker EXPORT shapetrackTargets
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
  LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
  FILE_SET HEADERS DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(EXPORT shapetrackTargets
  NAMESPACE shapetrack::
  DESTINATION ${SHAPETRACK_INSTALL_CMAKEDIR})

configure_package_config_file(${CMAKE_CURRENT_LIST_DIR}/shapetrackConfig.cmake.in
  ${CMAKE_CURRENT_BINARY_DIR}/shapetrackConfig.cmake
  INSTALL_DESTINATION ${SHAPETRACK_INSTALL_CMAKEDIR})
# 0.x: a minor version may change the API, so only the same major.minor is compatible.
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/shapetrackConfigVersion.cmake
  COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/shapetrackConfig.cmake
              ${CMAKE_CURRENT_BINARY_DIR}/shapetrackConfigVersion.cmake
  DESTINATION ${SHAPETRACK_INSTALL_CMAKEDIR})
