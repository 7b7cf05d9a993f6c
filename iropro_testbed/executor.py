"""TEST BED ONLY: the product's executor node with the simulator's ground truth as its world.

Why: executor tests (tests/ros/test_safety.py, the fault driver tests/ros/faultkit.py) must fail
only when execution is wrong, not when perception misreads a scene, so each detection comes from
``/baxter_sim/ground_truth`` (:class:`~iropro_testbed.ground_truth_world.GroundTruthWorld`). The
product's node takes its world source by injection and imports nothing from here.

    roslaunch iropro_baxter executor.launch library:=/path/iropro.db world:=ground_truth
"""

from __future__ import annotations


def main() -> None:
    """``scripts/testbed_executor``: the node named ``executor`` (same actions and services)."""
    import rospy

    from iropro_baxter.nodes.executor_node import run
    from iropro_testbed.ground_truth_world import GroundTruthWorld

    rospy.init_node("executor")
    run(world=GroundTruthWorld())


if __name__ == "__main__":
    main()
