"""Running scenarios (``iropro run``): the ROS side of :mod:`iropro_baxter.core.scenario`."""
