# yaml-language-server: $schema=../docs/schema/scenario.schema.json
# A car pulls out of a row of parked cars into the ego's lane; it is hidden by the parked
# cars until it turns out. The ego brakes behind it.
name: parked-pullout
description: Car pulling out between parked cars, occluded at first; the ego slows down
duration: 10
ego:
  motion:
    start: {x: 0, y: 0, yaw_deg: 0, speed: 8}
    segments:
      - {duration: 4.0}
      - {duration: 2.5, acceleration: -1.4}
objects:
  - id: pullout
    shape: car
    motion:
      start: {x: 47, y: -3.2, yaw_deg: 0, speed: 0}
      segments:
        - {duration: 2.0}                                   # parked
        - {duration: 1.5, acceleration: 1.5, yaw_rate_deg: 20}
        - {duration: 1.5, acceleration: 1.5, yaw_rate_deg: -20}
        - {duration: 5.0, acceleration: 0.5}
statics:
  - {id: parked_1, kind: car, shape: car, pose: {x: 28, y: -3.2, yaw_deg: 0}}
  - {id: parked_2, kind: car, shape: estate, pose: {x: 34, y: -3.2, yaw_deg: 0}}
  - {id: parked_3, kind: van, shape: van, pose: {x: 40, y: -3.2, yaw_deg: 0}}
  - {id: parked_4, kind: car, shape: car, pose: {x: 55, y: -3.2, yaw_deg: 0}}
  - {id: parked_5, kind: car, shape: car, pose: {x: 61, y: -3.2, yaw_deg: 0}}
lanes:
  - {from: [-10, 0], to: [120, 0], width: 3.5}
  - {from: [-10, -3.2], to: [120, -3.2], width: 2.5}
