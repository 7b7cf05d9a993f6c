# Hidden test: swap two CUBEs with the claw on iRoPro's default positions through a free buffer.
# After the demonstration (c1 posB -> posM): c1 posM, c2 posC, posB and posA free; the claw does
# not reach posA, so the buffer must be posB.
name: h3-swap-cubes-claw-defaults
description: Teach a claw CUBE move, then swap c1 (posM) and c2 (posC) through the free place the claw reaches.
world:
  scene:
    objects:
      - {name: c1, type: CUBE, at: posB}
      - {name: c2, type: CUBE, at: posC}
operations:
  - demonstrate:
      name: move-claw
      arm: left
      steps:
        - gripper: open
        - pose: {relative_to: c1, offset: [0, 0, -0.02]}
        - gripper: close
        - pose: {relative_to: posM, offset: [0, 0, 0.033]}
        - gripper: open
  - solve:
      name: swap
      goals: [on c1 posC, on c2 posM]
      expect_length: 3
expect: {demonstrations: 1, edits: 0}
