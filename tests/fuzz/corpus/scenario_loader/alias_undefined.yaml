objects:
  - *nothing
