duration: 5
ego:
  motion:
    start: {x: 0, y: 0, speed: 900}
objects:
  - id: a
    shape: car
    motion:
      start: {x: 20, y: 0, speed: 10}
      segments:
        - {duration: 100, acceleration: 49}
