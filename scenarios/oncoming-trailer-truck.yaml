# yaml-language-server: $schema=../docs/schema/scenario.schema.json
# Oncoming traffic with unusual outlines: a car towing a low trailer (the upper layers pass
# over the trailer bed) followed by a rigid truck; the ego keeps its lane. Monte-Carlo
# perturbations vary speeds and positions (`shapetrack simulate --perturb`, `shapetrack mc`).
name: oncoming-trailer-truck
description: Oncoming car with trailer followed by a truck, with Monte-Carlo perturbations
duration: 8
ego:
  motion:
    start: {x: 0, y: 0, yaw_deg: 0, speed: 10}
objects:
  - id: car_trailer
    shape: car_trailer
    motion:
      start: {x: 110, y: 3.5, yaw_deg: 180, speed: 15}
  - id: truck
    shape: truck
    motion:
      start: {x: 140, y: 3.6, yaw_deg: 180, speed: 15}
sensor_defaults:
  clutter_rate: 2
perturbations:
  speed_scale: [0.85, 1.15]
  longitudinal_offset: [-5, 5]
  lateral_offset: [-0.3, 0.3]
  yaw_offset_deg: [-1, 1]
  range_sigma: [0.05, 0.15]
lanes:
  - {from: [-10, 0], to: [200, 0], width: 3.5}
  - {from: [-10, 3.5], to: [200, 3.5], width: 3.5}
