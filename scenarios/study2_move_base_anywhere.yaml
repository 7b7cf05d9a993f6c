# User study, task 2: reuse the taught suction action for a new problem (a new goal).
name: study2-move-base-anywhere
description: Teach move-suction (posA to posB) once, then solve a new problem - the BASE onto posM.
world:
  scene:
    objects:
      - {name: base1, type: BASE, at: posA}
operations:
  - demonstrate:
      name: move-suction
      arm: right
      steps:
        - gripper: open
        - pose: {relative_to: base1, offset: [0, 0, 0.0]}
        - gripper: close
        - pose: {relative_to: posB, offset: [0, 0, 0.05]}
        - gripper: open
  - solve:
      name: to-posM
      goals: [on base1 posM]
      expect_length: 1
expect: {demonstrations: 1, edits: 0}
