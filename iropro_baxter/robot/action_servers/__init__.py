"""Python 3 versions of the Baxter SDK's action servers (Rethink's are Python 2 only).

``/robot/limb/<side>/follow_joint_trajectory`` (trajectory_server), ``/robot/end_effector/<side>_gripper/
gripper_action`` (gripper_server) and ``/robot/head/head_action`` (head_server), with the upstream
names, parameters and behaviour, for a real Baxter or baxter_sim. Run them with ``rosrun iropro_baxter
joint_trajectory_action_server`` (``gripper_action_server``, ``head_action_server``) or
``roslaunch iropro_baxter action_servers.launch``; entry points in :mod:`.main`.
"""
