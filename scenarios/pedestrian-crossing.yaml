# yaml-language-server: $schema=../docs/schema/scenario.schema.json
# A pedestrian steps out from behind a parked van and crosses in front of the braking ego.
name: pedestrian-crossing
description: Pedestrian crossing from behind a parked van while the ego brakes to a stop
duration: 10
ego:
  motion:
    start: {x: 0, y: 0, yaw_deg: 0, speed: 8}
    segments:
      - {duration: 3.0}
      - {duration: 4.0, acceleration: -2.0}   # stops at x = 40
      - {duration: 3.0}
objects:
  - id: pedestrian
    shape: pedestrian
    motion:
      start: {x: 47, y: -6, yaw_deg: 90, speed: 1.4}
statics:
  - id: parked_van
    shape: van
    kind: van
    pose: {x: 40, y: -3.5, yaw_deg: 0}
lanes:
  - {from: [-10, 0], to: [80, 0], width: 3.5}
