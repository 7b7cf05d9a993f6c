# The default scene of sim.launch: three objects on iRoPro's table. The table, the marked
# positions and the object types (BASE/CUBE/ROOF) are the defaults of
# iropro_baxter/core/tabletop.py; a scene file states only what differs (table:, positions:,
# object_types: {CUBE: {dims: [...]}}), all in the robot `base` frame (metres).
objects:
  - {name: obj1, type: BASE, at: posA}
  - {name: obj2, type: CUBE, at: posC}
  - {name: obj3, type: ROOF, at: posM}
seed: 0
gravity: -9.81
