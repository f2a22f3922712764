objects:
  - id: d
    shape: {polygon: [[0,0],[0,0],[1,0],[1,1],[1,1],[0,1]]}
    motion: {start: {x: 20, y: 0}}
