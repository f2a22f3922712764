objects:
  - id: line
    shape: {polygon: [[0,0],[1,0],[2,0],[3,0]]}
    motion: {start: {x: 20, y: 0}}
