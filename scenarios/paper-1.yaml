# yaml-language-server: $schema=../docs/schema/scenario.schema.json
# Paper Fig. 6: an oncoming estate car (rounded front, like the C-Class Estate) turns to its
# right inside the field of view of the standing ego. Its right side faces the sensors briefly
# at the start; after the turn it drives away and shows its back.
name: paper-1
description: Oncoming estate car turning to its right in front of the standing ego
duration: 10
ego:
  motion:
    start: {x: 0, y: 0, yaw_deg: 0, speed: 0}
objects:
  - id: estate
    shape: estate
    kind: car
    motion:
      start: {x: 45, y: -6, yaw_deg: 180, speed: 7}
      segments:
        - {duration: 2.0}                      # straight towards the ego, seen from its right front
        - {duration: 3.0, yaw_rate_deg: -30}   # 90 deg turn to its right, radius ~13 m
        - {duration: 5.0, acceleration: 0.5}   # drives away, back towards the sensors
lanes:
  - {from: [-10, -6], to: [60, -6], width: 3.5}
  - {from: [18, -10], to: [18, 50], width: 3.5}
