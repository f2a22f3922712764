base: &b {id: a, shape: car, motion: {start: {x: 20, y: 0}}}
objects:
  - *b
  - <<: *b
    id: c
