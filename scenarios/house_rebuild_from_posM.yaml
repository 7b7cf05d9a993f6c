# A house that is already built when the session starts (BASE-CUBE-ROOF on posM), rebuilt on
# posB, on iRoPro's default positions. The user takes the house apart once by demonstration
# (the ROOF to posC with the claw, the CUBE to posA with the suction), generalises the two
# actions as in Table I task 5, and asks for the house on posB: the BASE and the CUBE can only
# go through posA, posM and posB (suction), the ROOF through posC, posM and posB (claw).
name: house-rebuild-from-posM
description: Take a built house apart by demonstration, then rebuild it on posB.
world:
  scene:
    objects:
      - {name: base1, type: BASE, at: posM}
      - {name: cube1, type: CUBE, on: base1}
      - {name: roof1, type: ROOF, on: cube1}
operations:
  - demonstrate:
      name: move-claw
      arm: left
      steps:
        - gripper: open
        - pose: {relative_to: roof1, offset: [0, 0, -0.032], yaw: -1.5708}
        - gripper: close
        - pose: {relative_to: posC, offset: [0, 0, 0.023], yaw: -1.5708}
        - gripper: open
  - change_type: {action: move-claw, parameter: obj, type: object}
  - change_type: {action: move-claw, parameter: from, type: element}
  - change_type: {action: move-claw, parameter: to, type: element}
  - edit: {action: move-claw, add_preconditions: ["thin ?obj", "stackable ?obj ?to"]}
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
  - change_type: {action: move-suction, parameter: from, type: element}
  - change_type: {action: move-suction, parameter: to, type: element}
  - edit: {action: move-suction, add_preconditions: ["flat ?obj", "stackable ?obj ?to"]}
  - solve:
      name: house-on-posB
      goals: [on base1 posB, on cube1 base1, on roof1 cube1]
      max_length: 3
expect: {demonstrations: 2, edits: 8}
