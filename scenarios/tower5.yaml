# A tower of 5 CUBEs on posM, on iRoPro's default positions, with both arms: a claw stack and a
# suction stack, each demonstrated once and generalised (`from`, `to`: ELEMENT). After the two
# demonstrations c1-c2-c3 stand on posM, and c5 sits on c4 on posC, which only the claw reaches;
# the tower's top CUBE ends 25 cm above the table.
name: tower5
description: Teach a claw and a suction CUBE stack, then build a 5-CUBE tower on posM.
world:
  scene:
    objects:
      - {name: c1, type: CUBE, at: posM}
      - {name: c2, type: CUBE, at: posB}
      - {name: c3, type: CUBE, at: posA}
      - {name: c4, type: CUBE, at: posC}
      - {name: c5, type: CUBE, on: c4}
operations:
  - demonstrate:
      name: stack-claw
      arm: left
      steps:
        - gripper: open
        - pose: {relative_to: c2, offset: [0, 0, -0.02]}     # fingers around the CUBE's upper part
        - gripper: close
        - pose: {relative_to: c1, offset: [0, 0, 0.033]}     # c2 resting on c1
        - gripper: open
  - change_type: {action: stack-claw, parameter: from, type: element}
  - change_type: {action: stack-claw, parameter: to, type: element}
  - demonstrate:
      name: stack-suction
      arm: right
      steps:
        - gripper: open
        - pose: {relative_to: c3, offset: [0, 0, 0.0]}       # cup on the top face
        - gripper: close
        - pose: {relative_to: c2, offset: [0, 0, 0.06]}      # c3 let go ~1 cm above c2
        - gripper: open
  - change_type: {action: stack-suction, parameter: from, type: element}
  - change_type: {action: stack-suction, parameter: to, type: element}
  - solve:
      name: tower5
      goals: [on c1 posM, on c2 c1, on c3 c2, on c4 c3, on c5 c4]
      max_length: 4
expect: {demonstrations: 2, edits: 4}
