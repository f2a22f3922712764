# yaml-language-server: $schema=../docs/schema/scenario.schema.json
# The ego overtakes a cyclist riding near the right road edge; the cyclist slides along the
# right-hand sensor's field of view and leaves it beside the ego.
name: cyclist-overtaken
description: Ego at 13 m/s overtakes a cyclist at 5 m/s, 2 m to its right
duration: 8
ego:
  motion:
    start: {x: 0, y: 0, yaw_deg: 0, speed: 13}
objects:
  - id: cyclist
    shape: bicycle
    motion:
      start: {x: 30, y: -2.0, yaw_deg: 0, speed: 5}
      segments:
        - {duration: 3.0, yaw_rate_deg: 2}
        - {duration: 3.0, yaw_rate_deg: -2}
lanes:
  - {from: [-10, 0], to: [150, 0], width: 3.5}
