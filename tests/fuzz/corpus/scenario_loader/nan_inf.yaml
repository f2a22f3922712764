duration: .nan
physics_dt: .inf
ego:
  motion:
    start: {x: -.inf, y: nan, yaw_deg: 0, speed: 1e400}
