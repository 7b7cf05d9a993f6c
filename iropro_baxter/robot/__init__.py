"""Robot client API over the Baxter SDK topics: the same code drives a real Baxter and baxter_sim.

Like the Rethink SDK, these classes never call ``rospy.init_node``: the program does, once.

>>> robot = Robot(); robot.enable()
>>> left = Limb("left"); left.move_to_neutral()
>>> claw = Gripper("left"); claw.calibrate(); claw.close(block=True)
>>> q = IK().solve("left", (0.65, 0.4, 0.0), (0, 1, 0, 0))
"""

from .gripper import Gripper, GripperError
from .ik import IK
from .limb import Limb, MotionTimeout
from .robot import Robot
from .wait import RobotTimeout

__all__ = ["Robot", "Limb", "Gripper", "IK", "RosRobotIO", "Kinect", "RobotTimeout", "MotionTimeout", "GripperError"]


def __getattr__(name: str) -> object:
    """``Kinect`` and ``RosRobotIO`` are imported on first use: they need numpy (the cloud, the pose
    maths), which a bare pip install of the client classes may lack."""
    if name == "Kinect":
        from .kinect import Kinect

        return Kinect
    if name == "RosRobotIO":
        from .io import RosRobotIO

        return RosRobotIO
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
