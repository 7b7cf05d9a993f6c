# User study, task 5: "do not stack a CUBE on a ROOF". Once `to` is an ELEMENT the planner may put
# a CUBE on a ROOF; adding the precondition `stackable ?obj ?to` (perceived from the object types)
# forbids it, so the same goal becomes unsolvable, while a CUBE on a BASE is still planned.
name: study5-no-cube-on-roof
description: Generalised suction action; the stackable condition stops CUBE-on-ROOF plans.
world:
  scene:
    objects:
      - {name: base1, type: BASE, at: posA}
      - {name: cube1, type: CUBE, at: posB}
      - {name: roof1, type: ROOF, at: posC}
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
      name: cube-on-roof-before
      goals: [on cube1 roof1]
      execute: none
      expect_length: 1                 # without the condition, the planner would do it
  - edit: {action: move-suction, add_preconditions: ["stackable ?obj ?to"]}
  - solve:
      name: cube-on-roof-after
      goals: [on cube1 roof1]
      expect_plan: false               # now refused, with a diagnosis
  - solve:
      name: cube-on-base
      goals: [on cube1 base1]
      expect_length: 1
expect: {demonstrations: 1, edits: 3}
