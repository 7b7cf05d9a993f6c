# Hidden test: a 4-CUBE tower on posB with both arms, each doing the part only it can reach:
# c2 starts on posA (suction only), c3 on posC (claw only). Demonstrations: the claw moves c3
# posC -> posM, the suction arm takes c4 off c2 (posA) and stacks it on c3 (posM).
# After them: posB c1, posA c2, posM c3-c4, posC free.
name: h2-tower4-both-arms-posB
description: Teach a claw move and a suction stack, generalise both, build c1-c2-c3-c4 on posB.
world:
  scene:
    objects:
      - {name: c1, type: CUBE, at: posB}
      - {name: c2, type: CUBE, at: posA}
      - {name: c3, type: CUBE, at: posC}
      - {name: c4, type: CUBE, on: c2}
operations:
  - demonstrate:
      name: move-claw
      arm: left
      steps:
        - gripper: open
        - pose: {relative_to: c3, offset: [0, 0, -0.02]}
        - gripper: close
        - pose: {relative_to: posM, offset: [0, 0, 0.033]}
        - gripper: open
  - change_type: {action: move-claw, parameter: from, type: element}
  - change_type: {action: move-claw, parameter: to, type: element}
  - demonstrate:
      name: stack-suction
      arm: right
      steps:
        - gripper: open
        - pose: {relative_to: c4, offset: [0, 0, 0.0]}
        - gripper: close
        - pose: {relative_to: c3, offset: [0, 0, 0.06]}
        - gripper: open
  - change_type: {action: stack-suction, parameter: from, type: element}
  - change_type: {action: stack-suction, parameter: to, type: element}
  - solve:
      name: tower-posB
      goals: [on c1 posB, on c2 c1, on c3 c2, on c4 c3]
      max_length: 4
expect: {demonstrations: 2, edits: 4}
