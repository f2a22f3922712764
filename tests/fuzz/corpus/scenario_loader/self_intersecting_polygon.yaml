objects:
  - id: bowtie
    shape: {polygon: [[0,0],[2,2],[2,0],[0,2]]}
    motion: {start: {x: 20, y: 0}}
