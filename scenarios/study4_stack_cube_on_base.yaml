# User study, task 4: stack a CUBE on a BASE by generalising the suction action's types:
# obj BASE -> OBJECT (a CUBE is an object), to POSITION -> ELEMENT (a BASE is an element).
name: study4-stack-cube-on-base
description: Teach move-suction on a BASE, change its types, then put the CUBE on the BASE.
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
  - change_type: {action: move-suction, parameter: obj, type: object}
  - change_type: {action: move-suction, parameter: to, type: element}
  - solve:
      name: cube-on-base
      goals: [on cube1 base1]
      expect_length: 1
expect: {demonstrations: 1, edits: 2}
