# Tension of the cable bundle: the drive's answer to one coupling step.
# Published by the motor driver (or a tension player) on cable/tension, one
# message for each mantle/attachment message, stamped with that message's
# coupling instant t_k: the simulator holds this tension over [t_k, t_k + step]
# (eq. 19's actuation load). SI units (REP-103).
std_msgs/Header header

float64 tension      # total tension of the cable bundle F (N), never negative
