# Paper Table I, task 3: rebuild task 2's 4-CUBE tower on a different position, claw from top.
# The world starts where task 2 ended (a tower c1..c4 on posC); the same one demonstrated action,
# generalised to ELEMENT, unstacks and restacks it on posM in the same order. `clear ?obj` (the
# paper adds it by hand) is inferred from the demonstration: the moved CUBE had nothing on it.
name: table1-task3-rebuild-tower4
description: Teach "stack a CUBE with the claw" once, then rebuild a 4-CUBE tower from posC on posM.
world:
  scene:
    positions:
      - {name: posA, x: 0.656, y: -0.16}
      - {name: posB, x: 0.76, y: -0.01}
      - {name: posC, x: 0.656, y: 0.25}
      - {name: posM, x: 0.656, y: 0.05}
    objects:
      - {name: c1, type: CUBE, at: posC}
      - {name: c2, type: CUBE, on: c1}
      - {name: c3, type: CUBE, on: c2}
      - {name: c4, type: CUBE, at: posB}
operations:
  - demonstrate:                       # c4 onto the 3-high tower: the user completes task 2's tower
      name: stack-claw
      arm: left
      steps:
        - gripper: open
        - pose: {relative_to: c4, offset: [0, 0, -0.02]}
        - gripper: close
        - pose: {relative_to: c3, offset: [0, 0, 0.033]}
        - gripper: open
  - change_type: {action: stack-claw, parameter: from, type: element}
  - change_type: {action: stack-claw, parameter: to, type: element}
  - solve:
      name: rebuild-on-posM
      goals: [on c1 posM, on c2 c1, on c3 c2, on c4 c3]
      max_length: 8
expect: {demonstrations: 1, edits: 2}
