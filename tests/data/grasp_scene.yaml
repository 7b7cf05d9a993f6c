# Test scene: a CUBE for the right (suction) arm, a ROOF for the left (claw) arm, a BASE between.
table: {size: [0.7, 1.5], center_xy: [0.75, 0.0], top_z: -0.22}
objects:
  - {name: cube1, type: CUBE, at: posA}
  - {name: roof1, type: ROOF, at: posC}
  - {name: base1, type: BASE, at: posM}
seed: 0
