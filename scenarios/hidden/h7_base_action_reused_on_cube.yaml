# Hidden test: an action taught on a BASE, copied, and the original's object re-typed to CUBE
# (`change_type`), so one demonstration serves both types. Place height is stored without the
# held object's height and execution adds back the bound object's (README "Poses and grasps").
# After the demonstration: base1 posM, cube1 posB.
name: h7-base-action-reused-on-cube
description: Teach a suction BASE move, copy it, re-type the original to CUBE, then move both objects.
world:
  scene:
    objects:
      - {name: base1, type: BASE, at: posA}
      - {name: cube1, type: CUBE, at: posB}
operations:
  - demonstrate:
      name: move-suction
      arm: right
      steps:
        - gripper: open
        - pose: {relative_to: base1, offset: [0, 0, 0.0]}
        - gripper: close
        - pose: {relative_to: posM, offset: [0, 0, 0.05]}
        - gripper: open
  - copy: {action: move-suction, as: move-base}
  - change_type: {action: move-suction, parameter: obj, type: cube}
  - solve:
      name: cube-to-posA-base-to-posB
      goals: [on cube1 posA, on base1 posB]
      expect_length: 2
expect: {demonstrations: 1, edits: 2}
