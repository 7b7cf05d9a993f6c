# Benchmark scene: six objects, incl. a two-object stack, on the default table
# (iropro_baxter/core/tabletop.py).
objects:
  - {name: obj1, type: BASE, at: posA}
  - {name: obj2, type: CUBE, at: posC}
  - {name: obj3, type: ROOF, at: posM}
  - {name: obj4, type: CUBE, at: posB, yaw: 0.4}
  - {name: obj5, type: ROOF, on: obj4}
  - {name: obj6, type: BASE, xy: [0.55, 0.05], yaw: 1.5708, color: [0.9, 0.8, 0.1, 1.0]}
seed: 1
gravity: -9.81
