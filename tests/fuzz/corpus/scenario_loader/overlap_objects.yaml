duration: 2
objects:
  - id: a
    shape: car
    motion:
      start: {x: 20, y: 0, speed: 0}
  - id: b
    shape: van
    motion:
      start: {x: 21, y: 0.5, speed: 0}
statics:
  - id: wall
    shape: {box: {length: 2, width: 2}}
    pose: {x: 1, y: 0}
