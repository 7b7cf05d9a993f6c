"""Teaching by demonstration: recording keyframes from the robot state."""
