preset: default
grid:
  num_particles: 200
  alpha: 0.05
