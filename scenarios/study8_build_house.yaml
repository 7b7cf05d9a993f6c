# User study, task 8: build a house (BASE, CUBE on it, ROOF on top) with both grippers.
# Suction for flat objects, claw for thin ones: `flat ?obj` / `thin ?obj` keep each action to
# the objects its gripper can hold; `stackable ?obj ?to` keeps the house's order.
name: study8-build-house
description: Two taught actions (suction and claw), generalised, build BASE-CUBE-ROOF on posM.
world:
  scene:
    objects:
      - {name: base1, type: BASE, at: posM}
      - {name: cube1, type: CUBE, at: posB}
      - {name: roof1, type: ROOF, at: posC}
operations:
  - demonstrate:
      name: move-suction
      arm: right
      steps:
        - gripper: open
        - pose: {relative_to: cube1, offset: [0, 0, 0.0]}
        - gripper: close
        - pose: {relative_to: posA, offset: [0, 0, 0.06]}   # CUBE (5 cm) onto posA
        - gripper: open
  - change_type: {action: move-suction, parameter: obj, type: object}
  - change_type: {action: move-suction, parameter: to, type: element}
  - edit: {action: move-suction, add_preconditions: ["flat ?obj", "stackable ?obj ?to"]}
  - demonstrate:
      name: move-claw
      arm: left
      steps:
        - gripper: open
        - pose: {relative_to: roof1, offset: [0, 0, -0.032], yaw: -1.5708}
        - gripper: close
        - pose: {relative_to: base1, offset: [0, 0, 0.023], yaw: -1.5708}   # ROOF onto the BASE
        - gripper: open
  - change_type: {action: move-claw, parameter: obj, type: object}
  - change_type: {action: move-claw, parameter: from, type: element}   # the ROOF now stands on the BASE
  - change_type: {action: move-claw, parameter: to, type: element}
  - edit: {action: move-claw, add_preconditions: ["thin ?obj", "stackable ?obj ?to"]}
  - solve:
      name: house
      goals: [on cube1 base1, on roof1 cube1]
      expect_length: 3
expect: {demonstrations: 2, edits: 7}
