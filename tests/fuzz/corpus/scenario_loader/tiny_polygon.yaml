objects:
  - id: dust
    shape: {polygon: [[0,0],[1e-9,0],[0,1e-9]]}
    motion: {start: {x: 20, y: 0}}
