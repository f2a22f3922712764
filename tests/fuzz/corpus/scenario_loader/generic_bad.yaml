duration: 0.5
sensors:
  - {model: generic, beams: 10.5, step_deg: 0.2, fov_deg: 0, elevations_deg: [2, 1], layers: [], physics: {}}
  - {model: ideal, fov_deg: 90, beams: 3}
