pipeline:
  dbscan: {min_points: 3}
