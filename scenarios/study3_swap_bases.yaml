# User study, task 3: swap two BASE objects. Needs "the destination is clear" (which iRoPro's
# users added by hand; our inference already adds clear(?to) and clear(?obj)). The ROOF on posC
# keeps the only free place in reach of the suction arm (posA) for the intermediate move.
name: study3-swap-bases
description: After the demonstration (base1 posA to posM), swap base1 (posM) and base2 (posB).
world:
  scene:
    objects:
      - {name: base1, type: BASE, at: posA}
      - {name: base2, type: BASE, at: posB}
      - {name: roof1, type: ROOF, at: posC}
operations:
  - demonstrate:
      name: move-suction
      arm: right
      steps:
        - gripper: open
        - pose: {relative_to: base1, offset: [0, 0, 0.0]}
        - gripper: close
        - pose: {relative_to: posM, offset: [0, 0, 0.05]}
        - gripper: open
  - solve:
      name: swap
      goals: [on base1 posB, on base2 posM]
      expect_length: 3
expect: {demonstrations: 1, edits: 0}
