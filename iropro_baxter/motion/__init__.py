"""Collision-free arm motion over the planning scene (issue 15): checking, planning, trajectories.

Outside the pure core because it uses pybullet (a private DIRECT client for collision checking)
and OMPL; never rospy, so it runs the same next to the simulator and on a real robot.

Entry points: :class:`~iropro_baxter.motion.planner.MotionPlanner` (``plan``, ``plan_line``,
``check``, ``fk``), the module-level :func:`~iropro_baxter.motion.planner.plan`, and the errors
of :mod:`iropro_baxter.motion.errors`. Scenes come from
:func:`iropro_baxter.core.planning_scene.from_perceived`.
"""
