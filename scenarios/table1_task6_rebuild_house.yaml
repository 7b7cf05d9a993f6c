# Paper Table I, task 6: rebuild task 5's house on a different position (claw & suction from top).
# As in the paper, task 6 continues from task 5: the same two demonstrations and generalisation
# edits build the house on posB, then a second problem moves it to posM - a Tower of Hanoi with
# `stackable` standing for "larger objects never go on smaller ones". All four positions are
# within reach of both arms (the planner does not know reach, see README "Scenarios").
name: table1-task6-rebuild-house
description: Task 5 (build BASE-CUBE-ROOF on posB with two taught actions), then rebuild the house on posM.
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
  - solve:
      name: rebuild-on-posM
      goals: [on base1 posM, on cube1 base1, on roof1 cube1]
      max_length: 7
expect: {demonstrations: 2, edits: 8}
