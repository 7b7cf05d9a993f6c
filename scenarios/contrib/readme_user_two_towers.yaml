# Written from the README alone by a user who had read no code and no shipped scenario (issue 7,
# "a scenario written by someone else from the README alone runs"); kept as they wrote it.
name: readme-user-two-towers
description: >
  Teach a suction stack of a CUBE onto a CUBE and a suction unstack of a CUBE onto a position,
  generalise the moved object's type to object, build a 2-CUBE tower at posM, then move its top
  CUBE onto the third CUBE at posA. A BASE occupies posC (the suction arm cannot reach it) so the
  planner never sends the arm there.
world:
  scene:
    objects:
      - {name: cube1, type: CUBE, at: posA}
      - {name: cube2, type: CUBE, at: posM}
      - {name: cube3, type: CUBE, at: posB}
      - {name: base1, type: BASE, at: posC}     # keeps posC (unreachable for the suction arm) occupied
  seed: 0
  noise: false
operations:
  - demonstrate:
      name: stack-suction
      arm: right                                 # suction
      steps:
        - gripper: open
        - pose: {relative_to: cube1, offset: [0, 0, 0.0], yaw: 0.0}       # cup on the CUBE's top centre
        - gripper: close
        - pose: {relative_to: cube2, offset: [0, 0, 0.0525], yaw: 0.0}    # held CUBE (5 cm) + 2.5 mm above cube2
        - gripper: open
  - demonstrate:
      name: unstack-suction
      arm: right
      steps:
        - gripper: open
        - pose: {relative_to: cube1, offset: [0, 0, 0.0], yaw: 0.0}
        - gripper: close
        - pose: {relative_to: posA, offset: [0, 0, 0.0525], yaw: 0.0}
        - gripper: open
  - change_type: {action: stack-suction, parameter: obj, type: object}
  - change_type: {action: unstack-suction, parameter: obj, type: object}
  - solve:
      name: build-tower
      goals: [on cube3 cube2]
      planner: auto
      execute: autonomous
      expect_length: 1
  - solve:
      name: move-top
      goals: [on cube3 cube1, on cube1 posA, on cube2 posM, clear cube2, clear cube3]
      planner: auto
      execute: autonomous
      expect_length: 2
expect: {demonstrations: 2, edits: 2, goal_perceived: true, goal_ground_truth: true}
