# Hidden test: reverse a 3-CUBE tower in place on posM with the claw, default positions.
# After the demonstration (c3 off the top -> posC): posM c1-c2, posC c3, posB free.
# Goal posM c3-c2-c1: needs 6 moves (posA is out of the claw's reach).
name: h6-reverse-tower-claw
description: Teach a claw unstack, generalise from/to, rebuild the tower upside down on posM.
world:
  scene:
    objects:
      - {name: c1, type: CUBE, at: posM}
      - {name: c2, type: CUBE, on: c1}
      - {name: c3, type: CUBE, on: c2}
operations:
  - demonstrate:
      name: move-claw
      arm: left
      steps:
        - gripper: open
        - pose: {relative_to: c3, offset: [0, 0, -0.02]}
        - gripper: close
        - pose: {relative_to: posC, offset: [0, 0, 0.033]}
        - gripper: open
  - change_type: {action: move-claw, parameter: from, type: element}
  - change_type: {action: move-claw, parameter: to, type: element}
  - solve:
      name: reversed
      goals: [on c3 posM, on c2 c3, on c1 c2]
      max_length: 6
expect: {demonstrations: 1, edits: 2}
