# State of the drive: Maxon DC motor, planetary gearhead and crank.
# Published by the driver on motor/state. SI units (REP-103).
std_msgs/Header header

float64 voltage_command  # last valid voltage command, before clamping (V)
float64 voltage          # terminal voltage applied to the armature (V)
float64 current          # armature current (A)
float64 speed            # motor shaft angular speed, before the gearhead (rad/s)
float64 crank_angle      # crank (gearhead output) angle, wrapped to [0, 2 pi) (rad)
float64 crank_speed      # crank angular speed (rad/s)
float64 torque           # electromagnetic motor torque k_t * i (N m)
float64 load_torque      # cable load torque reflected to the motor shaft (N m)
float64 stroke           # cable stroke the crank has pulled from its slack position (m)
float64 stroke_rate      # its rate of change (m/s)
bool current_limited     # true while the amplifier's current limit is active
