objects:
  - {id: a, shape: car, motion: {start: {x: 20, y: 0}}}
  - {id: a, shape: car, motion: {start: {x: 40, y: 0}}}
  - {id: ego, shape: car, motion: {start: {x: 60, y: 0}}}
