# Issue-4 demo scene: a BASE on posA (demonstration posA -> posB), a second BASE on an extra marked
# spot "posE" (replay posE -> posM; posC, y = +0.25, is out of the suction arm's reach), and a CUBE
# on "posD" for the change of type (replay posD -> posA). Nothing stands on the demo's path.
objects:
  - {name: base1, type: BASE, at: posA}
  - {name: base2, type: BASE, xy: [0.55, -0.02]}
  - {name: cube1, type: CUBE, xy: [0.5, -0.24]}   # "posD": clear of the arm reaching posE
seed: 0
