# Written from the README alone by a user who had read no code and no shipped scenario (issue 7,
# "a scenario written by someone else from the README alone runs"); kept as they wrote it.
name: readme-user-claw-swap
description: >
  Claw (left) arm only, 3 CUBEs. Teach one claw action that stacks a CUBE on a CUBE, generalise
  its from/to to element, build a 2-CUBE tower on posM, then rebuild it upside down on posM.
world:
  scene:
    positions:                         # all reachable by the claw (as table1_task1-4)
      - {name: posA, x: 0.656, y: -0.16}
      - {name: posM, x: 0.656, y: 0.05}
      - {name: posC, x: 0.656, y: 0.25}
    objects:
      - {name: cube1, type: CUBE, at: posA}
      - {name: cube2, type: CUBE, at: posM}
      - {name: cube3, type: CUBE, at: posC}
  seed: 0
  noise: false
operations:
  - demonstrate:
      name: move-cube-claw
      arm: left
      steps:
        - gripper: open
        - pose: {relative_to: cube3, offset: [0, 0, -0.02], yaw: 0.0}    # fingers on its upper part
        - gripper: close
        - pose: {relative_to: cube1, offset: [0, 0, 0.033], yaw: 0.0}    # 0.05 - 0.02 + 3 mm above cube1's top
        - gripper: open
  # after the demonstration: posA: cube1 with cube3 on it, posM: cube2, posC: clear
  - change_type: {action: move-cube-claw, parameter: to, type: element}     # also onto a position
  - change_type: {action: move-cube-claw, parameter: from, type: element}   # also off another CUBE
  - solve:
      name: tower-on-posM
      goals: [on cube3 cube2, on cube2 posM]     # one step: cube3 from cube1 onto cube2
      planner: optimal
      execute: autonomous
      expect_length: 1
  # now: posA: cube1, posM: cube2 with cube3 on it, posC: clear
  - solve:
      name: tower-upside-down
      goals: [on cube2 cube3, on cube3 posM]     # cube3 off, cube2 off, cube3 back on posM, cube2 on it
      planner: optimal
      execute: autonomous
      expect_length: 4
expect: {demonstrations: 1, edits: 2, goal_perceived: true, goal_ground_truth: true}
