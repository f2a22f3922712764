# yaml-language-server: $schema=../../docs/schema/sweep.schema.json
# The paper-2 family (issue 27, docs/accuracy.md "Across the envelope"): an oncoming car passes
# the driving ego and leaves the field of view, at ego speeds of 0 to 30 m/s and target speeds
# of 10 to 40 m/s, on the left lane (as in paper-2) and on the right, at 12.5 and 25 Hz.
# Each speed moves with its start x so that ego and car meet at x = 0 after 16.4 s whatever
# the speeds (as in paper-2: 607 m at 10 + 27 m/s); the occluder stays at x = 175. 64 points
# of 20 runs:
#   shapetrack mc --sweep-file scenarios/sweeps/paper-2-family.yaml --out OUT
scenario: ../paper-2.yaml
mode: grid
runs: 20
seed: 1
trackers: [grid, box, kf]
parameters:
  - keys: [ego.motion.start.speed, ego.motion.start.x]
    values: [[0, 0], [10, -164], [20, -328], [30, -492]]
  - keys: ['objects[oncoming].motion.start.speed', 'objects[oncoming].motion.start.x']
    values: [[10, 164], [20, 328], [30, 492], [40, 656]]
  - key: objects[oncoming].motion.start.y
    values: [3.5, -3.5]
  - key: sensor_defaults.frequency_hz
    values: [12.5, 25]
