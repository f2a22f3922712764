# yaml-language-server: $schema=../docs/schema/scenario.schema.json
# Paper Fig. 7-8: an oncoming car on the left lane at about 27 m/s over ground, passing a small
# occluder between the lanes, leaving the field of view at about t = 16 s. The ego drives at
# 10 m/s on the right lane; the car comes into the 300 m range at about t = 8 s.
name: paper-2
description: Oncoming car on the left lane at 27 m/s passes a small occluder and leaves the FOV at ~16 s
duration: 20
ego:
  shape: car
  motion:
    start: {x: 0, y: 0, yaw_deg: 0, speed: 10}
objects:
  - id: oncoming
    shape: estate
    kind: car
    motion:
      start: {x: 607, y: 3.5, yaw_deg: 180, speed: 27}
statics:
  - id: occluder
    kind: static
    shape: {box: {length: 0.8, width: 0.5}, height: [0.0, 1.2]}
    pose: {x: 175, y: 1.75, yaw_deg: 0}
lanes:
  - {from: [-50, 0], to: [700, 0], width: 3.5}
  - {from: [-50, 3.5], to: [700, 3.5], width: 3.5}
