# Test scene: a CUBE for the right (suction) arm, a ROOF for the left (claw) arm, a BASE between.
objects:
  - {name: cube1, type: CUBE, at: posA}
  - {name: roof1, type: ROOF, at: posC}
  - {name: base1, type: BASE, at: posM}
seed: 0
