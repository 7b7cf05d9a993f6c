# Hidden test: goals that cannot be met, each expected to find no plan, then a goal already true
# and a feasible one in the same session. Suction only. roof1 lies off the positions (on nothing).
# After the demonstration: base1 posA, cube1 posM, posB free, posC free but out of reach.
name: h8-impossible-goals
description: Unreachable posC, a CUBE on a ROOF (never stackable), a goal already true, then a real plan.
world:
  scene:
    objects:
      - {name: base1, type: BASE, at: posA}
      - {name: cube1, type: CUBE, at: posB}
      - {name: roof1, type: ROOF, xy: [0.56, 0.10]}
operations:
  - demonstrate:
      name: move-suction
      arm: right
      steps:
        - gripper: open
        - pose: {relative_to: cube1, offset: [0, 0, 0.0]}
        - gripper: close
        - pose: {relative_to: posM, offset: [0, 0, 0.06]}
        - gripper: open
  - change_type: {action: move-suction, parameter: obj, type: object}
  - change_type: {action: move-suction, parameter: from, type: element}
  - change_type: {action: move-suction, parameter: to, type: element}
  - edit: {action: move-suction, add_preconditions: ["flat ?obj", "stackable ?obj ?to"]}
  - solve:
      name: base-to-posC
      goals: [on base1 posC]
      expect_plan: false
      expect_diagnosis: out_of_reach
  - solve:
      name: cube-on-roof
      goals: [on cube1 roof1]
      expect_plan: false
      expect_diagnosis: blocked_precondition   # stackable cube1 roof1 never holds
  - solve:
      name: already-true
      goals: [on base1 posA, on cube1 posM]
      expect_length: 0
  - solve:
      name: cube-on-base
      goals: [on cube1 base1]
      expect_length: 1
expect: {demonstrations: 1, edits: 4}
