"""Collision-free arm motion over the planning scene (issue 15): checking, planning, trajectories.

Outside the pure core because it uses pybullet (a private DIRECT client for collision checking)
and OMPL; never rospy, so it runs the same next to the simulator and on a real robot.
"""
