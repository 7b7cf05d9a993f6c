# A client's progress on the simulator's clock (sim-time mode only; README "Sim time and CPU load").
# baxter_sim does not step /clock more than a small lead beyond the slowest live lease, so a
# client that gets no CPU for a while finds the world where it left it. Published on
# /baxter_sim/lease by iropro_baxter.robot.sim_lease; a real robot has no such topic.
string holder     # who holds the lease (the node name); one lease per holder
time observed     # the latest sim time (/clock) the holder has seen
bool release      # true: the holder is done, the lease ends at once
