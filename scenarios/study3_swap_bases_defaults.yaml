# User study, task 3 on iRoPro's default scene: swap two BASE objects, with posA and posC both
# free. The suction arm (right) cannot reach posC near the table; reach-aware planning rules it
# out, so the intermediate move uses posA (before, the ROOF of study3_swap_bases.yaml had to be
# parked on posC). "The destination is clear" is inferred (iRoPro's users added it by hand).
name: study3-swap-bases-defaults
description: After the demonstration (base1 posA to posM), swap base1 (posM) and base2 (posB).
world:
  scene:
    objects:
      - {name: base1, type: BASE, at: posA}
      - {name: base2, type: BASE, at: posB}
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
      planner: ff  # FF alone picks posC as the buffer when nothing rules it out
      expect_length: 3
expect: {demonstrations: 1, edits: 0}
