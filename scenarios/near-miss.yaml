# yaml-language-server: $schema=../docs/schema/scenario.schema.json
# Pre-crash: an oncoming car at 14 m/s drives straight 0.3 m off the ego's left side (its
# center 2.1 m left of the ego's lane center) while the ego keeps 12 m/s: it passes the ego's
# front-left corner, then its left side, 0.3 m apart. Verified from the closed-form truth
# (tests/eval/test_collision_run.cc): minimum gap 0.300 m from t = 3.2 s, no collision, and the
# reference warning (the collision predictor on the truth, 0.2 m margin) never warns; any
# tracker warning is a false one. The lateral perturbation keeps the gap in 0.27-0.33 m, above
# the 0.2 m margin, in every run of `shapetrack mc scenarios/near-miss.yaml --runs 30` (seed 1).
name: near-miss
description: Oncoming car passes the ego's front-left corner and side 0.3 m apart
duration: 8
ego:
  shape: car
  motion:
    start: {x: 0, y: 0, yaw_deg: 0, speed: 12}
objects:
  - id: oncoming
    shape: car
    kind: car
    motion:
      start: {x: 90, y: 2.1, yaw_deg: 180, speed: 14}
perturbations:
  speed_scale: [0.9, 1.1]
  ego_speed_scale: [0.95, 1.05]
  longitudinal_offset: [-5, 5]
  lateral_offset: [-0.04, 0.04]
  range_sigma: [0.05, 0.15]
lanes:
  - {from: [-20, 0], to: [150, 0], width: 3.5}
  - {from: [-20, 3.5], to: [150, 3.5], width: 3.5}
