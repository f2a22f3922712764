objects:
  - id: w
    shape: car
    motion:
      start: {x: 1, y: 1}
      segments: [{duration: 1}]
      waypoints: [{x: 0, y: 0, speed: 1}, {x: 9, y: 0, speed: 1}]
