# yaml-language-server: $schema=../docs/schema/scenario.schema.json
# Pre-crash: an oncoming car turns left across the ego's path and they collide (left turn across
# path). The car drives 8 m/s on the left lane, starts turning at t = 1 s with a constant
# 15 deg/s; the ego keeps 11 m/s. The bodies are kinematic, so they pass through each other and
# the overlap is the truth. Verified from the closed-form truth (tests/eval/test_collision_run.cc):
# the ego's front-right corner first touches the car at t = 2.98 s, the outlines overlap until
# t = 3.4 s; the reference warning (the collision predictor on the truth, 2 s horizon, 0.2 m
# margin) starts at t = 1.02 s, the first sweep of the turn. In each of the 30 perturbed runs of
# `shapetrack mc scenarios/crash.yaml --runs 30` (seed 1) they collide, first at t = 2.78-3.18 s.
name: crash
description: Oncoming car turns left across the ego's path at 15 deg/s; they collide at t = 2.98 s
duration: 6
ego:
  shape: car
  motion:
    start: {x: 0, y: 0, yaw_deg: 0, speed: 11}
objects:
  - id: turning
    shape: car
    kind: car
    motion:
      start: {x: 62, y: 3.5, yaw_deg: 180, speed: 8}
      segments:
        - {duration: 1}
        - {duration: 6, yaw_rate_deg: 15}
perturbations:
  speed_scale: [0.97, 1.03]
  ego_speed_scale: [0.97, 1.03]
  longitudinal_offset: [-1.5, 1.5]
  lateral_offset: [-0.2, 0.2]
  yaw_offset_deg: [-1, 1]
  range_sigma: [0.05, 0.15]
lanes:
  - {from: [-20, 0], to: [120, 0], width: 3.5}
  - {from: [-20, 3.5], to: [120, 3.5], width: 3.5}
