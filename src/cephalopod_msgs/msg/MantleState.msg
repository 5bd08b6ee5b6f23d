# State of the mantle (axisymmetric Cosserat shell) and its fluid loads.
# Published by the simulator on mantle/state. SI units (REP-103).
# Axial quantities are positive apex-first (the vehicle's forward direction).
std_msgs/Header header

float64 volume                   # inner volume of the mantle U (m^3)
float64 volume_rate              # dU/dt (m^3/s); negative while jetting
float64 velocity                 # swimming velocity V, area-weighted mean axial speed (m/s)
float64 position                 # axial position of the vehicle, travelled distance (m)
float64 thrust                   # jet thrust force, eq. 15 third term (N)
float64 drag                     # drag force, eq. 15 first term (N)
float64 added_mass_force         # added-mass force, eq. 15 second term (N)
float64 thrust_power             # thrust power W_t of eq. 22 (W)
float64 elastic_power            # elastic power W_e of eq. 22 (W)
float64 cable_tension            # cable tension applied as actuation load (N)
float64 attachment_displacement  # mean inward radial displacement of the cable attachment band (m)
float64 attachment_velocity      # its rate of change (m/s)
float64[] r                      # meridian profile radius at the nodes, apex to nozzle (m)
float64[] z                      # meridian profile axial coordinate at the nodes, in the body frame (m)
# Every scalar output of the shell model by name, those above included (cephalopod_sim/shell/outputs.py):
# an output added to the model appears here without a message change.
string[] diagnostic_names        # names of the shell's scalar outputs (SCALAR_OUTPUTS, unitless names)
float64[] diagnostic_values      # their values (SI, the unit of each in SCALAR_OUTPUTS)
