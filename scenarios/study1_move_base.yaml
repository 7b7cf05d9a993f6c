# User study, task 1: teach "move BASE with suction" by demonstration, then use it.
name: study1-move-base
description: Teach a suction pick-and-place of a BASE from posA to posM, then move it to posB.
world:
  scene:
    objects:
      - {name: base1, type: BASE, at: posA}
  seed: 0
operations:
  - demonstrate:
      name: move-suction
      arm: right                       # right = suction gripper
      steps:
        - gripper: open
        - pose: {relative_to: base1, offset: [0, 0, 0.0]}      # cup on the top face
        - gripper: close
        - pose: {relative_to: posM, offset: [0, 0, 0.05]}      # BASE (4 cm) released 1 cm above posM
        - gripper: open
  - solve:
      name: to-posB
      goals: [on base1 posB]
      expect_length: 1
expect:
  demonstrations: 1
  edits: 0
