objects:
  - id: far
    shape: {box: {length: 1e300, width: 1e-300}}
    motion: {start: {x: 1e308, y: -1e308, speed: 200}}
