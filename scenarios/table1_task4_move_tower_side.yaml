# Paper Table I, task 4: build a tower, then move it without taking it apart - claw from the top
# and from the side. Two demonstrations: the top stack (as in task 1) and a side grasp that takes
# a CUBE by its lower half with the gripper tilted 75 deg from vertical (`pitch: 1.3`), fingertips
# under its centre so a pile on it is held level (the claw pinches the CUBE above too). As in the
# paper, `clear ?obj` is removed from the side action (it was inferred: the demonstrated CUBE had
# nothing on it), so the planner may move a CUBE with a pile on it: the tower moves in one step.
name: table1-task4-move-tower-side
description: Teach a top stack and a side-grasp move; build a 3-CUBE tower on posC, then move it to posM whole.
world:
  scene:
    positions:
      - {name: posA, x: 0.656, y: -0.16}
      - {name: posB, x: 0.76, y: -0.01}
      - {name: posC, x: 0.656, y: 0.25}
      - {name: posM, x: 0.656, y: 0.05}
    objects:
      - {name: c1, type: CUBE, at: posC}
      - {name: c2, type: CUBE, at: posM}
      - {name: c3, type: CUBE, at: posB}
operations:
  - demonstrate:
      name: stack-claw
      arm: left
      steps:
        - gripper: open
        - pose: {relative_to: c3, offset: [0, 0, -0.02]}
        - gripper: close
        - pose: {relative_to: c1, offset: [0, 0, 0.033]}
        - gripper: open
  - change_type: {action: stack-claw, parameter: from, type: element}
  - change_type: {action: stack-claw, parameter: to, type: element}
  - demonstrate:
      name: move-side
      arm: left
      steps:
        - gripper: open
        - pose: {relative_to: c2, offset: [0, 0, -0.022], pitch: 1.3}  # fingers round its lower half, under its centre
        - gripper: close
        - pose: {relative_to: posA, offset: [0, 0, 0.03], pitch: 1.3}   # resting on the table at posA
        - gripper: open
  - edit: {action: move-side, remove_preconditions: ["clear ?obj"]}
  - solve:
      name: tower3
      goals: [on c1 posC, on c2 c1, on c3 c2]
      max_length: 4
  - solve:
      name: move-tower
      goals: [on c1 posM, on c2 c1, on c3 c2]
      expect_length: 1
expect: {demonstrations: 2, edits: 3}
