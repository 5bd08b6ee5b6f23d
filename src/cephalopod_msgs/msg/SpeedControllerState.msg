# State of the speed_controller after each motor/state it took (published on controller/state).
# The stamp is that motor/state's (simulated time). SI units (REP-103).
std_msgs/Header header

float64 target_pulse_rate    # the target in force (1/s)
float64 measured_pulse_rate  # rate of the last complete crank revolution, or the stall bound (1/s); NaN before the first
float64 voltage_command      # the command published, within the output limits (V)
float64 feedforward          # its feedforward part (V)
float64 proportional         # its proportional part (V)
float64 integral             # its integral part (V)
uint32 pulses                # complete crank revolutions measured since the start (count)
bool saturated               # the command is at an output limit (the integral is held)
bool input_ok                # false while the input watchdog has tripped (0 V commanded)
