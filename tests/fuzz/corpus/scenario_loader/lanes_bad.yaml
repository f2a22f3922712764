lanes:
  - {from: [0, 0]}
  - {from: [0], to: [1, 2, 3], width: 0}
  - 7
