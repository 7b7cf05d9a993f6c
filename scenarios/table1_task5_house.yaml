# Paper Table I, task 5: build a house with BASE, CUBE, ROOF - claw and suction from top.
# Suction keeps to flat objects (`flat ?obj`), the claw to thin ones (`thin ?obj`), and
# `stackable ?obj ?to` is the Tower-of-Hanoi rule (nothing on a ROOF, a BASE only on a BASE or
# the table). All four positions are within reach of both arms (iRoPro's posA and posC are not:
# posA is out of the claw's reach, posC out of the suction's), so any free one can be used.
name: table1-task5-house
description: Two demonstrated actions, generalised, build BASE-CUBE-ROOF on posB.
world:
  scene:
    positions:
      - {name: posA, x: 0.656, y: -0.16}
      - {name: posB, x: 0.76, y: -0.01}
      - {name: posC, x: 0.55, y: 0.12}
      - {name: posM, x: 0.656, y: 0.05}
    objects:
      - {name: base1, type: BASE, at: posA}
      - {name: cube1, type: CUBE, at: posM}
      - {name: roof1, type: ROOF, at: posC}
operations:
  - demonstrate:
      name: move-suction
      arm: right
      steps:
        - gripper: open
        - pose: {relative_to: base1, offset: [0, 0, 0.0]}
        - gripper: close
        - pose: {relative_to: posB, offset: [0, 0, 0.05]}
        - gripper: open
  - change_type: {action: move-suction, parameter: obj, type: object}
  - change_type: {action: move-suction, parameter: from, type: element}
  - change_type: {action: move-suction, parameter: to, type: element}
  - edit: {action: move-suction, add_preconditions: ["flat ?obj", "stackable ?obj ?to"]}
  - demonstrate:
      name: move-claw
      arm: left
      steps:
        - gripper: open
        - pose: {relative_to: roof1, offset: [0, 0, -0.032], yaw: -1.5708}
        - gripper: close
        - pose: {relative_to: base1, offset: [0, 0, 0.023], yaw: -1.5708}   # ROOF onto the BASE (now on posB)
        - gripper: open
  - change_type: {action: move-claw, parameter: obj, type: object}
  - change_type: {action: move-claw, parameter: from, type: element}
  - change_type: {action: move-claw, parameter: to, type: element}
  - edit: {action: move-claw, add_preconditions: ["thin ?obj", "stackable ?obj ?to"]}
  - solve:
      name: house
      goals: [on base1 posB, on cube1 base1, on roof1 cube1]
      max_length: 3
expect: {demonstrations: 2, edits: 8}
