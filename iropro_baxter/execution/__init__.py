"""Executing taught programs on the robot."""
