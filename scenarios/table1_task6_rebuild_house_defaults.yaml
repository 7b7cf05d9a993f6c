# Paper Table I, task 6 on iRoPro's default positions: task 5 (build the house on posB), then
# rebuild it on posM. A Tower of Hanoi whose two spare places each suit only one arm: posA the
# suction arm (BASE and CUBE), posC the claw (the ROOF).
name: table1-task6-rebuild-house-defaults
description: Task 5 on the default positions, then rebuild the house on posM.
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
        - pose: {relative_to: base1, offset: [0, 0, 0.023], yaw: -1.5708}
        - gripper: open
  - change_type: {action: move-claw, parameter: obj, type: object}
  - change_type: {action: move-claw, parameter: from, type: element}
  - change_type: {action: move-claw, parameter: to, type: element}
  - edit: {action: move-claw, add_preconditions: ["thin ?obj", "stackable ?obj ?to"]}
  - solve:
      name: house
      goals: [on base1 posB, on cube1 base1, on roof1 cube1]
      max_length: 3
  - solve:
      name: rebuild-on-posM
      goals: [on base1 posM, on cube1 base1, on roof1 cube1]
      max_length: 7
expect: {demonstrations: 2, edits: 8}
