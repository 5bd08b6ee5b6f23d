# State of the mantle's cable attachment band at one coupling instant t_k:
# the shell's half of the lockstep coupling (docs/CONTRACTS.md, "Coupling").
# Published by the simulator on mantle/attachment once per coupling step; the
# drive answers on cable/tension, stamped t_k, and the simulator does not
# integrate past t_k until it holds that answer. SI units (REP-103).
std_msgs/Header header           # stamp: the coupling instant t_k (simulated time)

float64 displacement             # mean inward radial displacement of the band, r0 - r (m)
float64 velocity                 # its rate of change (m/s)
float64 step                     # coupling step: the drive answers for [t_k, t_k + step] (s)
uint32 reset_count               # simulator resets so far (count): the drive returns to its slack start when it changes
