# User study, task 7: stack a ROOF on a CUBE with the claw action, after changing `to` to ELEMENT.
name: study7-roof-on-cube
description: Teach move-claw on a ROOF, generalise `to` to ELEMENT, then put the ROOF on the CUBE.
world:
  scene:
    objects:
      - {name: roof1, type: ROOF, at: posC}
      - {name: cube1, type: CUBE, at: posB}
operations:
  - demonstrate:
      name: move-claw
      arm: left
      steps:
        - gripper: open
        - pose: {relative_to: roof1, offset: [0, 0, -0.032], yaw: -1.5708}
        - gripper: close
        - pose: {relative_to: posM, offset: [0, 0, 0.023], yaw: -1.5708}
        - gripper: open
  - change_type: {action: move-claw, parameter: to, type: element}
  - solve:
      name: roof-on-cube
      goals: [on roof1 cube1]
      expect_length: 1
expect: {demonstrations: 1, edits: 1}
