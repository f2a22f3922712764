duration: 5
objects:
  - id: a
    shape: car
    motion:
      start: {x: 20, y: 0, speed: 2}
      segments:
        - {duration: 10, acceleration: -1}
