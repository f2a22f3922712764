duration: 5
objects:
  - id: a
    shape: car
    motion:
      start: {x: 20, y: 0, yaw_deg: 0, speed: 5}
      segments:
        - {duration: -2, acceleration: 1}
        - {duration: 0}
