objects:
  - id: w
    shape: car
    motion:
      waypoints:
        - {x: 0, y: 0, speed: 0}
        - {x: 0, y: 0, speed: 0}
        - {x: 10, y: 0, speed: 0}
        - {x: 0, y: 0.001, speed: 5}
      corner_radius: -1
