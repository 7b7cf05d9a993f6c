# iRoPro-like table in front of Baxter. All coordinates in the robot `base` frame (metres).
# The table top is at z = -0.22 (reachable by both arms with the gripper pointing down).
table:
  size: [0.7, 1.5]        # x, y extent
  center_xy: [0.75, 0.0]
  top_z: -0.22
# iRoPro's marked positions (config/planning_domain.yaml world_positions)
positions:
  - {name: posC, x: 0.656, y: 0.25}
  - {name: posM, x: 0.656, y: -0.02}
  - {name: posA, x: 0.656, y: -0.33}
  - {name: posB, x: 0.76, y: -0.01}
# BASE/CUBE/ROOF have iRoPro's template dims (x*y*z); override with object_types: {CUBE: {dims: [...]}}
objects:
  - {name: obj1, type: BASE, at: posA}
  - {name: obj2, type: CUBE, at: posC}
  - {name: obj3, type: ROOF, at: posM}
seed: 0
gravity: -9.81
