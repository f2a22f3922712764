preset: paper
grid: {cell_size: 0.05, num_particles: 100}
