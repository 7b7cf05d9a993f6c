"""The test bed of iropro-baxter: everything that exists to exercise the product in the simulator.

Scenario files and ``iropro run`` (:mod:`iropro_testbed.scenario`, :mod:`iropro_testbed.cli`),
private ROS masters and process trees for tests and benchmarks (:mod:`iropro_testbed.rosproc`,
:mod:`iropro_testbed.proctree`), the simulator's ground truth as a world source
(:mod:`iropro_testbed.ground_truth_world`, :mod:`iropro_testbed.sim_tools`) and ``make demo``
(:mod:`iropro_testbed.demo`). This package may import ``baxter_sim``; the product
(``iropro_baxter``, ``iropro_gui``) never imports this package or ``baxter_sim``
(``tests/test_layering.py``).
"""
