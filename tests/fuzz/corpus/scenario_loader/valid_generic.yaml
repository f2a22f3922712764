duration: 0.5
sensor_defaults: {frequency_hz: 10, physics: {max_echoes: 2}}
sensors:
  - {x: 0, y: 0, z: 1.8, model: generic, fov_deg: 360, beams: 900, elevations_deg: [-2, 0, 2]}
  - {x: 1, y: 0, model: generic, fov_deg: 120.5, step_deg: 0.35, elevations_deg: [0]}
objects:
  - {id: a, shape: {box: {length: 6, width: 2}}, motion: {start: {x: -30, y: 5, yaw_deg: 20, speed: 8}}}
