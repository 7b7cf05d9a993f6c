# A perceived object or a marked table position (pose and box in the `base` frame).
string name
string type                 # e.g. base, cube, roof, unknown, position
geometry_msgs/Pose pose
geometry_msgs/Vector3 dims  # box size (m): x <= y, z = height
