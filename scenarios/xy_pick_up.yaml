# Objects set down off the marked positions (`xy:`), more than 7 cm from every one: they are on
# nothing (no `on` fact, README "Objects off the marked positions"). An action demonstrated on
# such an object has no `from` parameter, so it picks up any clear object of its type wherever
# it lies. Each arm is taught on one such object and then asked to put another one on a position.
name: xy-pick-up
description: Teach suction and claw moves on objects off the positions, then put two more off-position objects on positions.
world:
  scene:
    objects:
      - {name: cube1, type: CUBE, xy: [0.70, -0.15], yaw: 0.3}
      - {name: cube2, type: CUBE, xy: [0.60, 0.10]}
      - {name: roof1, type: ROOF, xy: [0.74, 0.14]}
      - {name: roof2, type: ROOF, xy: [0.56, -0.08]}
operations:
  - demonstrate:
      name: move-suction
      arm: right
      steps:
        - gripper: open
        - pose: {relative_to: cube1, offset: [0, 0, 0.0]}
        - gripper: close
        - pose: {relative_to: posA, offset: [0, 0, 0.06]}
        - gripper: open
  - solve:
      name: cube2-on-posB
      goals: [on cube2 posB]
      expect_length: 1
  - demonstrate:
      name: move-claw
      arm: left
      steps:
        - gripper: open
        - pose: {relative_to: roof1, offset: [0, 0, -0.032], yaw: -1.5708}
        - gripper: close
        - pose: {relative_to: posC, offset: [0, 0, 0.023], yaw: -1.5708}
        - gripper: open
  - solve:
      name: roof2-on-posM
      goals: [on roof2 posM]
      expect_length: 1
expect: {demonstrations: 2, edits: 0}
