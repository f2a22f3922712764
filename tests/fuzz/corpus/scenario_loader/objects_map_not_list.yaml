duration: 5
objects:
  id: a
  shape: car
