# yaml-language-server: $schema=../docs/schema/scenario.schema.json
# Two cars cross in front of the waiting ego in opposite directions; the nearer one hides the
# farther one while they pass each other.
name: crossing-cars
description: Two cars crossing in front of the ego, one occluding the other
duration: 9
ego:
  motion:
    start: {x: 0, y: 0, yaw_deg: 0, speed: 0}
objects:
  - id: near_car
    shape: car
    motion:
      start: {x: 23.25, y: -40, yaw_deg: 90, speed: 10}
  - id: far_car
    shape: estate
    kind: car
    motion:
      start: {x: 26.75, y: 45, yaw_deg: -90, speed: 11}
lanes:
  - {from: [-10, 0], to: [22, 0], width: 3.5}
  - {from: [25, -50], to: [25, 50], width: 7}
