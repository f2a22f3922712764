shapetrack_test(sim_tests
  SOURCES test_polygon.cc test_trajectory.cc test_scenario.cc test_sensor.cc
  LIBS shapetrack::sim)
