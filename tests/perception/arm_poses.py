"""Left-arm configurations of the self-filter and occlusion tests (IK answers, gripper down)."""

#: The claw 10 cm above the top of a BASE on posC (IK of (0.656, 0.25, -0.08), gripper down).
ABOVE_POSC = {
    "left_s0": -1.096,
    "left_s1": -0.739,
    "left_e0": 0.414,
    "left_e1": 1.706,
    "left_w0": -0.477,
    "left_w1": 0.706,
    "left_w2": -2.79,
}

#: the claw round the top of a BASE on posC (IK of (0.656, 0.25, -0.175), gripper down)
ROUND_POSC_BASE = {
    "left_s0": -1.062,
    "left_s1": -0.527,
    "left_e0": 0.365,
    "left_e1": 1.613,
    "left_w0": -0.582,
    "left_w1": 0.595,
    "left_w2": -2.729,
}
#: the left arm stretched across to posB, its forearm between the camera and posC
ACROSS_TO_POSB = {
    "left_s0": -1.367,
    "left_s1": -0.431,
    "left_e0": 0.433,
    "left_e1": 0.981,
    "left_w0": -0.442,
    "left_w1": 1.101,
    "left_w2": 2.961,
}
