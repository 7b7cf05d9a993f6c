# Hidden test: take a 3-CUBE tower on posM apart onto three positions with the suction arm, on
# iRoPro's default positions. After the demonstration (c3 off the top -> posA): posM c1-c2,
# posA c3, posB free, posC out of reach. Goal c1 posB, c2 posM, c3 posA needs c2 parked on c3.
name: h5-unstack3-suction
description: Teach a suction unstack, generalise from/to, spread the tower over posB, posM and posA.
world:
  scene:
    objects:
      - {name: c1, type: CUBE, at: posM}
      - {name: c2, type: CUBE, on: c1}
      - {name: c3, type: CUBE, on: c2}
operations:
  - demonstrate:
      name: unstack-suction
      arm: right
      steps:
        - gripper: open
        - pose: {relative_to: c3, offset: [0, 0, 0.0]}
        - gripper: close
        - pose: {relative_to: posA, offset: [0, 0, 0.06]}
        - gripper: open
  - change_type: {action: unstack-suction, parameter: from, type: element}
  - change_type: {action: unstack-suction, parameter: to, type: element}
  - solve:
      name: spread
      goals: [on c1 posB, on c2 posM, on c3 posA]
      max_length: 3
expect: {demonstrations: 1, edits: 2}
