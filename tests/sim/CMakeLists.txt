shapetrack_test(sim_tests
  SOURCES test_polygon.cc test_trajectory.cc test_scenario.cc test_sensor.cc test_sensor_model.cc test_ldmrs.cc test_weather.cc test_truth_rate.cc test_scenario_override.cc test_generic.cc
  LIBS shapetrack::sim)

# The command line: `validate` exits 0 on the shipped scenarios, 2 with located messages on bad
# input (no crash), and `simulate` writes the five contract files.
if(TARGET shapetrack)
  file(GLOB shipped_scenarios ${PROJECT_SOURCE_DIR}/scenarios/*.yaml)
  add_test(NAME sim_cli_validate_shipped COMMAND shapetrack validate ${shipped_scenarios})
  add_test(NAME sim_cli_bad_input COMMAND sh -c [=[
    d=$(mktemp -d) && trap 'rm -rf "$d"' EXIT
    printf 'duration: -1\nbogus: 2\nduration: 3\n' > "$d/bad.yaml"
    "$1" validate "$d/bad.yaml" > "$d/out.txt"; rc=$?
    cat "$d/out.txt"
    [ "$rc" -eq 2 ] || { echo "exit $rc, expected 2"; exit 1; }
    grep -q "bad.yaml:1:11: duration: value -1 out of range" "$d/out.txt" || exit 1
    grep -q "bad.yaml:2:1: bogus: unknown key 'bogus'" "$d/out.txt" || exit 1
    grep -q "bad.yaml:3:1: duration: duplicate key 'duration' (first defined at line 1)" "$d/out.txt" || exit 1
    "$1" simulate "$d/bad.yaml" --out "$d/run" 2> "$d/err.txt"; rc=$?
    [ "$rc" -eq 2 ] || { echo "simulate exit $rc, expected 2"; exit 1; }
    printf 'duration: 0.2\n' > "$d/ok.yaml"
    "$1" simulate "$d/ok.yaml" --out "$d/run" --seed 4 || exit 1
    for f in scans.csv truth.csv objects.json ego.csv scenario.yaml visibility.csv; do [ -s "$d/run/$f" ] || { echo "missing $f"; exit 1; }; done
    head -1 "$d/run/scans.csv" | grep -qx 'time,sensor,layer,azimuth,range,x,y,label,true_x,true_y,echo,echo_width,flags,share' || exit 1
    head -1 "$d/run/truth.csv" | grep -qx 'time,object,x,y,yaw,vx,vy,yaw_rate,cog_x,cog_y' || exit 1
    head -1 "$d/run/ego.csv" | grep -qx 'time,speed,yaw_rate' || exit 1
    "$1" simulate "$d/run/scenario.yaml" --out "$d/again" --seed 4 || exit 1
    cmp "$d/run/scans.csv" "$d/again/scans.csv" && cmp "$d/run/scenario.yaml" "$d/again/scenario.yaml"
  ]=] sh $<TARGET_FILE:shapetrack>)
  # The generic lidar's keys: located errors, exit 2 (the cases one by one: test_generic.cc).
  add_test(NAME sim_cli_generic_bad_input COMMAND sh -c [=[
    d=$(mktemp -d) && trap 'rm -rf "$d"' EXIT
    printf 'duration: 1\nsensors:\n  - {model: generic, beams: 100, step_deg: 0.2, fov_deg: 400}\n  - {model: generic, flexres: [{start_deg: 0, step_deg: 0.25}]}\n  - {model: ldmrs, elevations_deg: [0]}\n' > "$d/bad.yaml"
    "$1" validate "$d/bad.yaml" > "$d/out.txt"; rc=$?
    cat "$d/out.txt"
    [ "$rc" -eq 2 ] || { echo "exit $rc, expected 2"; exit 1; }
    grep -q "bad.yaml:3:58: sensors\[0\].fov_deg: value 400 out of range: must be in \[0.1, 360\]" "$d/out.txt" || exit 1
    grep -q "bad.yaml:3:44: sensors\[0\].step_deg: give either beams or step_deg, not both" "$d/out.txt" || exit 1
    grep -q "bad.yaml:4:31: sensors\[1\].flexres: 'flexres' applies only with model ldmrs or ideal (this sensor's model is generic)" "$d/out.txt" || exit 1
    grep -q "bad.yaml:5:36: sensors\[2\].elevations_deg: 'elevations_deg' applies only with model generic (this sensor's model is ldmrs)" "$d/out.txt" || exit 1
    "$1" simulate "$d/bad.yaml" --out "$d/run" 2> "$d/err.txt"; rc=$?
    [ "$rc" -eq 2 ] || { echo "simulate exit $rc, expected 2"; exit 1; }
  ]=] sh $<TARGET_FILE:shapetrack>)
  set_tests_properties(sim_cli_validate_shipped sim_cli_bad_input sim_cli_generic_bad_input PROPERTIES LABELS unit)
endif()

# Golden hash: a seed gives the same scans with any standard library (every draw is the
# project's own, tracker/common/random.h), so the bytes of one short run are pinned here. A
# change of the hash means the simulation's numbers changed; if that is intended, re-record with
#   build/bin/shapetrack simulate tests/sim/data/golden.yaml --out /tmp/g --seed 13 --perturb
#   sha256sum /tmp/g/scans.csv /tmp/g/ego.csv
# paste the two hashes below and say why in the commit (the Monte-Carlo figures of
# docs/accuracy.md are then to be rechecked, as for the portable-randomness change).
# It runs the shapetrack program, so it carries _cli_ in its name: the sanitizer stage of .ci/run
# builds the unit-test executables only and leaves the _cli_ tests out.
# Renewed on purpose when `ldmrs` became the default sensor model (issue 24): golden.yaml's scans
# are now the ldmrs model's (echo columns, footprint, remission-limited range); golden-ideal.yaml
# is the same scenario on the `ideal` model and keeps the hash from before the ldmrs model existed.
if(TARGET shapetrack)
  add_test(NAME sim_cli_golden_scans_hash COMMAND sh -c [=[
    d=$(mktemp -d) && trap 'rm -rf "$d"' EXIT
    "$1" simulate "$2/tests/sim/data/golden.yaml" --out "$d/run" --seed 13 --perturb >/dev/null || exit 1
    "$1" simulate "$2/tests/sim/data/golden-ideal.yaml" --out "$d/ideal" --seed 13 --perturb >/dev/null || exit 1
    (cd "$d/run" && sha256sum -c <<SUMS
0b6401aee9b601f0a5787ed7926a8d11d7cb63ded4adf20a2278a6cb31503105  scans.csv
aabb9935a722b41c7e8d2eeba42218f23020432670fc0c3f28e495d2f42d2248  ego.csv
SUMS
    ) || exit 1
    cd "$d/ideal" && sha256sum -c <<SUMS
63dd739fdca81ea9c6cb821691284561cb1ab874abdef312c3ffb70ba9d18c65  scans.csv
aabb9935a722b41c7e8d2eeba42218f23020432670fc0c3f28e495d2f42d2248  ego.csv
SUMS
  ]=] sh $<TARGET_FILE:shapetrack> ${PROJECT_SOURCE_DIR})
  set_tests_properties(sim_cli_golden_scans_hash PROPERTIES LABELS unit)
endif()
