# User study, task 6: teach a new action with the other gripper - move a ROOF with the claw.
name: study6-move-roof-claw
description: Teach move-claw on a ROOF (left arm), then move the ROOF from posC to posB.
world:
  scene:
    objects:
      - {name: roof1, type: ROOF, at: posC}
operations:
  - demonstrate:
      name: move-claw
      arm: left                         # left = electric claw
      steps:
        - gripper: open
        - pose: {relative_to: roof1, offset: [0, 0, -0.032], yaw: -1.5708}   # fingers across its 4 cm
        - gripper: close
        - pose: {relative_to: posM, offset: [0, 0, 0.023], yaw: -1.5708}
        - gripper: open
  - solve:
      name: roof-to-posB
      goals: [on roof1 posB]
      expect_length: 1
expect: {demonstrations: 1, edits: 0}
