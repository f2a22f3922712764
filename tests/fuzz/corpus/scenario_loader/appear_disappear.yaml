objects:
  - {id: a, shape: car, appear: 5, disappear: 3, motion: {start: {x: 20, y: 0}}}
  - {id: b, shape: car, appear: -1, motion: {start: {x: 40, y: 0}}}
