# Tension of the cable bundle: the drive's answer to one exchange.
# Published by the motor driver (or a tension player) on cable/tension, one
# message for each mantle/attachment message, stamped with that message's
# exchange instant t_k: tension[j] is the tension at t_k + (j+1) h,
# j = 0 .. K-1, and the simulator's tension runs linearly through these values
# over the exchange (eq. 19's actuation load; h and K are the request's step
# and substeps). SI units (REP-103).
std_msgs/Header header

float64[] tension    # total tension of the cable bundle F (N) in each sub-step, K values, never negative
