# yaml-language-server: $schema=../docs/schema/scenario.schema.json
# An oncoming 12 m bus turns to its left across the front of the ego waiting at a junction:
# the long side sweeps through the field of view, the outline changes from front to side to back.
name: turning-bus
description: Oncoming bus turning left in front of the waiting ego (waypoints, rounded corner)
duration: 14
ego:
  motion:
    start: {x: 0, y: 0, yaw_deg: 0, speed: 0}
objects:
  - id: bus
    shape: bus
    motion:
      waypoints:
        - {x: 75, y: 3.5, speed: 9}
        - {x: 25, y: 3.5, speed: 5}
        - {x: 25, y: -45, speed: 8}
      corner_radius: 12
lanes:
  - {from: [-10, 0], to: [90, 0], width: 3.5}
  - {from: [-10, 3.5], to: [90, 3.5], width: 3.5}
  - {from: [25, -50], to: [25, 10], width: 7}
