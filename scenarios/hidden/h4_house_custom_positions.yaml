# Hidden test: a house (BASE + CUBE + ROOF) built at a position of the user's own, with five
# freely named positions (none of iRoPro's). Demonstrations move the CUBE to `spare` (suction)
# and the ROOF to spot2 (claw); the plan then builds the house on `home`.
name: h4-house-custom-positions
description: Five custom positions; teach a suction and a claw move, generalise, build BASE-CUBE-ROOF on home.
world:
  scene:
    positions:
      - {name: home, x: 0.72, y: -0.02}
      - {name: spot1, x: 0.62, y: -0.17}
      - {name: spot2, x: 0.60, y: 0.12}
      - {name: spot3, x: 0.72, y: 0.20}
      - {name: spare, x: 0.76, y: -0.17}
    objects:
      - {name: base1, type: BASE, at: spot1}
      - {name: cube1, type: CUBE, at: spot2}
      - {name: roof1, type: ROOF, at: spot3}
operations:
  - demonstrate:
      name: move-suction
      arm: right
      steps:
        - gripper: open
        - pose: {relative_to: cube1, offset: [0, 0, 0.0]}
        - gripper: close
        - pose: {relative_to: spare, offset: [0, 0, 0.06]}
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
        - pose: {relative_to: spot2, offset: [0, 0, 0.023], yaw: -1.5708}
        - gripper: open
  - change_type: {action: move-claw, parameter: obj, type: object}
  - change_type: {action: move-claw, parameter: from, type: element}
  - change_type: {action: move-claw, parameter: to, type: element}
  - edit: {action: move-claw, add_preconditions: ["thin ?obj", "stackable ?obj ?to"]}
  - solve:
      name: house-on-home
      goals: [on base1 home, on cube1 base1, on roof1 cube1]
      max_length: 3
expect: {demonstrations: 2, edits: 8}
