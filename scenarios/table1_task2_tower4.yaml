# Paper Table I, task 2: build a tower with 4 CUBEs, claw from top (the task-1 action, reused).
# One demonstration (stack a CUBE on another), generalised by changing `from` and `to` to ELEMENT
# so the same action moves a CUBE between positions and CUBEs. All positions are within the claw
# (left) arm's reach: iRoPro's posA is not, so this table has its 4th position at (0.656, -0.16).
name: table1-task2-tower4
description: Teach "stack a CUBE with the claw" once, generalise it, build a 4-CUBE tower on posC.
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
      - {name: c4, type: CUBE, at: posA}
operations:
  - demonstrate:
      name: stack-claw
      arm: left
      steps:
        - gripper: open
        - pose: {relative_to: c3, offset: [0, 0, -0.02]}     # fingers around the CUBE's upper part
        - gripper: close
        - pose: {relative_to: c1, offset: [0, 0, 0.033]}     # c3 resting on c1 (held 2 cm below its top)
        - gripper: open
  - change_type: {action: stack-claw, parameter: from, type: element}
  - change_type: {action: stack-claw, parameter: to, type: element}
  - solve:
      name: tower4
      goals: [on c1 posC, on c2 c1, on c3 c2, on c4 c3]
      max_length: 5
expect: {demonstrations: 1, edits: 2}
