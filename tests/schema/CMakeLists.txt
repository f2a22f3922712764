# The JSON Schemas of docs/schema/ (editor completion and checking of scenario and tracker config
# files) held against the loaders by test_schema.py, with Debian's python3-jsonschema and
# python3-yaml (tools/quickstart.sh installs both). schema_probe is the script's window on the
# tracker config loader and the option registry; scenarios go through `shapetrack validate`.
if(NOT TARGET shapetrack)
  return()
endif()

add_executable(schema_probe schema_probe.cc)
target_link_libraries(schema_probe PRIVATE shapetrack::sim nlohmann_json::nlohmann_json)
shapetrack_warnings(schema_probe)

# SHAPETRACK_PYTHON3: tests/CMakeLists.txt.
if(NOT SHAPETRACK_PYTHON3)
  message(WARNING "python3 not found: the schema tests are not registered")
  return()
endif()

set(script ${CMAKE_CURRENT_SOURCE_DIR}/test_schema.py)
# Both ways: every key, type and range the loaders accept is in the schemas, and the schemas
# accept nothing the loaders refuse (mutations of base documents through both).
add_test(NAME schema_cli_loader_agreement
  COMMAND ${SHAPETRACK_PYTHON3} ${script} agreement --source ${PROJECT_SOURCE_DIR}
          --shapetrack $<TARGET_FILE:shapetrack> --probe $<TARGET_FILE:schema_probe>)
# Every shipped scenario (and the docs' examples) validates with python3-jsonschema and starts
# with the yaml-language-server line that points editors at the schema.
add_test(NAME schema_shipped_files_validate
  COMMAND ${SHAPETRACK_PYTHON3} ${script} shipped --source ${PROJECT_SOURCE_DIR})
set_tests_properties(schema_cli_loader_agreement schema_shipped_files_validate PROPERTIES LABELS unit)
