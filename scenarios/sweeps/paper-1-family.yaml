# yaml-language-server: $schema=../../docs/schema/sweep.schema.json
# The paper-1 family (issue 27, docs/accuracy.md "Across the envelope"): the oncoming estate car
# of paper-1 turning to its right in front of the standing ego, at yaw rates of 10 to 40 deg/s
# (the 3 s turn is then 30 to 120 deg), seen at each LD-MRS scan frequency (the angular step
# follows: 0.125, 0.25, 0.5 deg), as a car, a van and an estate; the grid at the paper's
# Scenario-1 cells of 0.05 m. 36 points of 20 runs:
#   shapetrack mc --sweep-file scenarios/sweeps/paper-1-family.yaml --out OUT
scenario: ../paper-1.yaml
mode: grid
runs: 20
seed: 1
trackers: [grid, box, kf]
set: [grid.cell_size=0.05]
parameters:
  - key: objects[estate].motion.segments[1].yaw_rate_deg
    values: [-10, -20, -30, -40]
  - key: sensor_defaults.frequency_hz
    values: [12.5, 25, 50]
  - key: objects[estate].shape
    values: [car, van, estate]
