# Hidden test (outside tester, README only): a 4-CUBE tower with the RIGHT (suction) arm alone,
# on iRoPro's default positions. posC is out of the suction arm's reach, so c4 starts on c3.
# After the demonstration (c2 posB -> onto c1): posM c1-c2, posA c3-c4, posB free.
name: h1-tower4-suction
description: Teach one suction CUBE stack, generalise from/to, build a 4-CUBE tower on posM with the suction arm only.
world:
  scene:
    objects:
      - {name: c1, type: CUBE, at: posM}
      - {name: c2, type: CUBE, at: posB}
      - {name: c3, type: CUBE, at: posA}
      - {name: c4, type: CUBE, on: c3}
operations:
  - demonstrate:
      name: stack-suction
      arm: right
      steps:
        - gripper: open
        - pose: {relative_to: c2, offset: [0, 0, 0.0]}
        - gripper: close
        - pose: {relative_to: c1, offset: [0, 0, 0.06]}
        - gripper: open
  - change_type: {action: stack-suction, parameter: from, type: element}
  - change_type: {action: stack-suction, parameter: to, type: element}
  - solve:
      name: tower4
      goals: [on c1 posM, on c2 c1, on c3 c2, on c4 c3]
      max_length: 3
expect: {demonstrations: 1, edits: 2}
