# yaml-language-server: $schema=../docs/schema/scenario.schema.json
# A pickup with an open bed (U-shaped, concave from above) drives ahead on the left lane; the
# ego looks into the bed from behind, then overtakes and sees its side.
name: pickup-concave
description: Ego overtakes a pickup with an open bed (concave outline) on the left lane
duration: 10
ego:
  motion:
    start: {x: 0, y: 0, yaw_deg: 0, speed: 15}
objects:
  - id: pickup
    shape: pickup
    motion:
      start: {x: 22, y: 3.5, yaw_deg: 0, speed: 10}
lanes:
  - {from: [-10, 0], to: [200, 0], width: 3.5}
  - {from: [-10, 3.5], to: [200, 3.5], width: 3.5}
