# yaml-language-server: $schema=../docs/schema/scenario.schema.json
# Away from the LD-MRS set-up the trackers were tuned on: one 360 deg lidar (`model: generic`,
# docs/sensor.md) on a post at the origin, 10 Hz, beams 0.35 deg apart, four layers, and four
# rectangles 5-12 m long manoeuvring hard at 30-80 m all around it, one of them behind the
# sensor. It mirrors a public extended-object benchmark (one 360 deg lidar at the origin, 10 Hz,
# 0.35 deg beams, rectangles 5-12 m long at 30-80 m, strong manoeuvres; issue 27). Each target
# drives roughly on a circle about the sensor (the base yaw rate v / R keeps the range) with
# slaloms, turns and speed changes on top; ranges stay in 36-75 m.
name: generic-360
description: One 360 deg generic lidar at the origin (10 Hz, 0.35 deg, 4 layers); four manoeuvring rectangles 5-12 m long at 36-75 m all around it
duration: 10
ego:                          # no vehicle: a post carrying the sensor, standing at the origin
  kind: sensor post
  shape: {box: {length: 0.6, width: 0.6, center: [0, 0]}, height: [0, 1.0]}
  motion:
    start: {x: 0, y: 0, yaw_deg: 0, speed: 0}
objects:
  - id: car5                  # 5 m: slalom of +-20 deg/s around its circle (R = 50 m), brakes, accelerates
    kind: car
    shape: {box: {length: 5, width: 1.9, center: [1.5, 0]}, height: [0.3, 1.5]}
    motion:
      start: {x: 50, y: 0, yaw_deg: 90, speed: 10}
      segments:
        - {duration: 1.5, yaw_rate_deg: 31.5}
        - {duration: 1.5, yaw_rate_deg: -8.5}
        - {duration: 1.5, yaw_rate_deg: 31.5}
        - {duration: 1.5, acceleration: -3, yaw_rate_deg: -8.5}
        - {duration: 2, acceleration: 2, yaw_rate_deg: 15}
        - {duration: 2, yaw_rate_deg: 12}
  - id: van8                  # 8 m: straight, a 90 deg left turn at 30 deg/s, brakes, then accelerates through a right turn
    kind: van
    shape: {box: {length: 8, width: 2.3, center: [2.4, 0]}, height: [0.3, 2.6]}
    motion:
      start: {x: -40, y: -30, yaw_deg: -53, speed: 8}
      segments:
        - {duration: 2}
        - {duration: 3, yaw_rate_deg: 30}
        - {duration: 2, acceleration: -2}
        - {duration: 3, acceleration: 2, yaw_rate_deg: -20}
  - id: bus12                 # 12 m, behind-left of the sensor: an S about its circle (R = 62 m)
    kind: bus
    shape: {box: {length: 12, width: 2.5, center: [3.6, 0]}, height: [0.3, 3.2]}
    motion:
      start: {x: 0, y: 62, yaw_deg: 180, speed: 7}
      segments:
        - {duration: 2, yaw_rate_deg: 6.5}
        - {duration: 3, yaw_rate_deg: -8.5}
        - {duration: 3, yaw_rate_deg: 26.5}
        - {duration: 2}
  - id: truck10               # 10 m, behind the sensor (x < 0): an S about its circle (R = 67 m) while accelerating
    kind: truck
    shape: {box: {length: 10, width: 2.5, center: [3, 0]}, height: [0.3, 3.5]}
    motion:
      start: {x: -62, y: 25, yaw_deg: -112, speed: 9}
      segments:
        - {duration: 2, yaw_rate_deg: 7.7}
        - {duration: 3, yaw_rate_deg: 27.7}
        - {duration: 3, acceleration: 1.5, yaw_rate_deg: -12.3}
        - {duration: 2, yaw_rate_deg: 7.7}
sensors:
  - x: 0                      # on the post, at the origin
    y: 0
    z: 1.0                    # m; the lowest layer meets the ground at 95 m, beyond every target
    yaw_deg: 0                # 360 deg: the sweep starts (and its seam lies) behind, at azimuth 180 deg
    model: generic
    frequency_hz: 10          # one revolution per 0.1 s: a scan's points span the whole period
    fov_deg: 360
    step_deg: 0.35            # 1029 beams per layer and revolution (the last gap, at the seam, 0.2 deg)
    elevations_deg: [-0.6, -0.2, 0.2, 0.6]   # four layers; a 1.5 m car at 75 m is seen by the lower middle two
    max_range: 120
    range_sigma: 0.03         # m, 1 sigma (the generic default)
    ground: false             # the benchmark's world has no ground returns
