duration: 5
duration: 6
objects:
  - id: a
    id: b
    shape: car
    motion: {start: {x: 1, y: 1}}
