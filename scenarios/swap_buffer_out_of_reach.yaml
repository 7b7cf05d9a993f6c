# Swap two CUBEs when the only free place is out of one arm's reach. Both arms have a taught
# CUBE move. After the demonstrations cube1 is on posM, cube2 on posB, cube3 on posA, and posC
# is the only free position: the suction arm cannot reach it, so every move through posC must
# be the claw's (and cube3 cannot move at all: the claw does not reach posA).
name: swap-buffer-out-of-reach
description: Swap cube1 (posM) and cube2 (posB) through posC, the one free place, which only the claw reaches.
world:
  scene:
    objects:
      - {name: cube1, type: CUBE, at: posM}
      - {name: cube2, type: CUBE, at: posC}
      - {name: cube3, type: CUBE, on: cube1}
operations:
  - demonstrate:
      name: move-claw
      arm: left
      steps:
        - gripper: open
        - pose: {relative_to: cube2, offset: [0, 0, -0.02]}
        - gripper: close
        - pose: {relative_to: posB, offset: [0, 0, 0.033]}
        - gripper: open
  - demonstrate:
      name: move-suction
      arm: right
      steps:
        - gripper: open
        - pose: {relative_to: cube3, offset: [0, 0, 0.0]}    # cube3 off the top of cube1
        - gripper: close
        - pose: {relative_to: posA, offset: [0, 0, 0.06]}
        - gripper: open
  - change_type: {action: move-suction, parameter: from, type: element}
  - solve:
      name: swap
      goals: [on cube1 posB, on cube2 posM]
      expect_length: 3
expect: {demonstrations: 2, edits: 1}
