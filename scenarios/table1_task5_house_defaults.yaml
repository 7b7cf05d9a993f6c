# Paper Table I, task 5 on iRoPro's default positions: build a house with BASE, CUBE, ROOF with
# both arms. The original lists four positions both arms reach; here posA is the suction arm's
# only (the claw cannot reach it) and posC the claw's only (the suction arm reaches it only 9 cm
# above the table), so the ROOF may wait on posC or posM but never on posA.
name: table1-task5-house-defaults
description: Two demonstrated actions, generalised, build BASE-CUBE-ROOF on posB, on the default positions.
world:
  scene:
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
