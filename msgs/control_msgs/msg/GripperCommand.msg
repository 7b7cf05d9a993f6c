# Gripper set-point: opening (m for a parallel gripper; Baxter's servers read 0-100 %) and the
# largest effort allowed on the way (0 or less: the server's default).
float64 position
float64 max_effort
