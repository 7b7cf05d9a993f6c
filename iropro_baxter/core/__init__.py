"""Pure core of iropro-baxter: no rospy, no pybullet; unit-tested in milliseconds."""
