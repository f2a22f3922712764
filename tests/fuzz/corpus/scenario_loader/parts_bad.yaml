objects:
  - id: t
    shape:
      parts:
        - {polygon: [[0,0],[1,0],[1,1],[0,1]], height: [1, 0.5]}
        - {polygon: [[5,5],[6,5],[6,6],[5,6]], height: [0, 1]}
      height: [0, 2]
    motion: {start: {x: 20, y: 0}}
