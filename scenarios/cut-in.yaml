# yaml-language-server: $schema=../docs/schema/scenario.schema.json
# Pre-crash: a car overtakes the ego on the left lane at 27 m/s, cuts in 8 m in front of it
# (a 2 s lane change at +-7.4 deg/s from t = 3 s) and brakes at 6 m/s^2 to 12 m/s; the ego
# (22 m/s) brakes at 3 m/s^2 from t = 6 s to 10 m/s. Verified from the closed-form truth
# (tests/eval/test_collision_run.cc): no collision, minimum gap 0.50 m (ego front to car rear) at
# t = 9.34 s; the reference warning (the collision predictor on the truth: constant speeds, 2 s
# horizon, 0.2 m margin) warns from t = 6.98 s to 9.26 s, because it does not know that the ego
# keeps braking. The perturbations only shift the car by up to 0.15 m (minimum gap 0.35-0.65 m in
# the 30 runs of `shapetrack mc scenarios/cut-in.yaml --runs 30`, seed 1): larger speed or
# position changes would turn the near miss into a crash or a wide gap.
name: cut-in
description: Car overtakes and cuts in front of the braking ego; minimum gap 0.5 m at t = 9.3 s
duration: 11
ego:
  shape: car
  motion:
    start: {x: 0, y: 0, yaw_deg: 0, speed: 22}
    segments:
      - {duration: 6}
      - {duration: 4, acceleration: -3}
objects:
  - id: cutter
    shape: car
    kind: car
    motion:
      start: {x: -11.93, y: 3.5, yaw_deg: 0, speed: 27}
      segments:
        - {duration: 3}
        - {duration: 1, yaw_rate_deg: -7.4}
        - {duration: 1, yaw_rate_deg: 7.4}
        - {duration: 2.5, acceleration: -6}
perturbations:
  longitudinal_offset: [-0.15, 0.15]
  lateral_offset: [-0.15, 0.15]
  range_sigma: [0.05, 0.15]
lanes:
  - {from: [-50, 0], to: [300, 0], width: 3.5}
  - {from: [-50, 3.5], to: [300, 3.5], width: 3.5}
