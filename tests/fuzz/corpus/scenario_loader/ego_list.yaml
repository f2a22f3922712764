ego:
  - shape: car
