# Hidden test: a house built from a BASE and a CUBE lying off the marked positions (`xy:`, on
# nothing). Following README "Objects off the marked positions", the suction arm gets two
# actions: one taught on an off-position object (no `from`) and one taught from a position.
# The ROOF starts on posC; the claw's demonstration puts it on the CUBE (posM).
# After the demonstrations: base1 off the positions, cube1 on posM with roof1 on it.
name: h9-house-from-xy
description: Off-position BASE and CUBE, a suction move from the table and one from a position, a claw ROOF move; build the house on posB.
world:
  scene:
    objects:
      - {name: base1, type: BASE, xy: [0.60, -0.16], yaw: 0.2}
      - {name: cube1, type: CUBE, xy: [0.75, -0.18]}
      - {name: roof1, type: ROOF, at: posC}
operations:
  - demonstrate:
      name: pick-suction
      arm: right
      steps:
        - gripper: open
        - pose: {relative_to: cube1, offset: [0, 0, 0.0]}
        - gripper: close
        - pose: {relative_to: posA, offset: [0, 0, 0.06]}
        - gripper: open
  - change_type: {action: pick-suction, parameter: obj, type: object}
  - change_type: {action: pick-suction, parameter: to, type: element}
  - edit: {action: pick-suction, add_preconditions: ["flat ?obj", "stackable ?obj ?to"]}
  - demonstrate:
      name: move-suction
      arm: right
      steps:
        - gripper: open
        - pose: {relative_to: cube1, offset: [0, 0, 0.0]}
        - gripper: close
        - pose: {relative_to: posM, offset: [0, 0, 0.06]}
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
        - pose: {relative_to: cube1, offset: [0, 0, 0.023], yaw: -1.5708}
        - gripper: open
  - change_type: {action: move-claw, parameter: obj, type: object}
  - change_type: {action: move-claw, parameter: from, type: element}
  - change_type: {action: move-claw, parameter: to, type: element}
  - edit: {action: move-claw, add_preconditions: ["thin ?obj", "stackable ?obj ?to"]}
  - solve:
      name: house-on-posB
      goals: [on base1 posB, on cube1 base1, on roof1 cube1]
      max_length: 4
expect: {demonstrations: 3, edits: 11}
