duration: 3
objects:
  - id: w
    shape: pedestrian
    motion:
      waypoints: [{x: 10, y: 2, speed: 1.5}, {x: 12, y: -2, speed: 1.5}, {x: 15, y: -2, speed: 0.5}]
      corner_radius: 1
statics:
  - {id: post, shape: {box: {length: 0.3, width: 0.3}, height: [0, 1]}, pose: {x: 8, y: 4}}
