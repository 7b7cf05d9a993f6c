# The GUI walk-through of the user study's tasks 1-3 (tests/gui/test_gui_sim.py): base1 on posA,
# roof1 on posC (keeps posA the only free place for task 3's intermediate move), and base2 on the
# floor beside the table, out of the camera's view, until the "experimenter" puts it on posB for task 3.
objects:
  - {name: base1, type: BASE, at: posA}
  - {name: roof1, type: ROOF, at: posC}
  - {name: base2, type: BASE, xy: [0.75, -1.1]}
seed: 0
