# State of the mantle's cable attachment band at one exchange instant t_k:
# the shell's half of the lockstep coupling (docs/CONTRACTS.md, "Coupling").
# Published by the simulator on mantle/attachment once per exchange; the
# drive advances `substeps` sub-steps of `step` against the band extrapolated
# from here to second order (displacement, velocity, acceleration) and answers on cable/tension, stamped t_k, and the
# simulator does not integrate past t_k until it holds that answer. SI units (REP-103).
std_msgs/Header header           # stamp: the exchange instant t_k (simulated time)

float64 displacement             # mean inward radial displacement of the band at t_k, r0 - r (m)
float64 velocity                 # its rate of change at t_k (m/s)
float64 acceleration             # its second derivative at t_k (m/s^2)
float64 step                     # sub-step h: sub-step j covers [t_k + j h, t_k + (j+1) h] (s)
uint32 substeps                  # sub-steps K of this exchange (count): the drive answers for [t_k, t_k + K h]
uint32 reset_count               # simulator resets so far (count): the drive returns to its slack start when it changes
