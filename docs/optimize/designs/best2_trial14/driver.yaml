# best2_trial14: design of trial 14 of `optimize --config src/cephalopod_study/config/optimize_example.yaml --workers 2 --fresh` (2026-12-22 07:28 UTC), problem b6c6e7e9dab4e0a0
# Start file: driver.yaml
motor:
  terminal_resistance: 2.18
  terminal_inductance: 0.000238
  torque_constant: 0.0234
  speed_constant: 42.621
  rotor_inertia: 1.03e-06
  no_load_current: 0.0263
  no_load_speed: 508.94
  viscous_share: 0.2
amplifier:
  supply_voltage: 12.0
  current_limit: 2.0
gearhead:
  ratio: 51.0
  efficiency: 0.7
  inertia: 7.0e-08
crank:
  max_stroke: 0.01618816417703308
  guide_distance: 0.04
  inertia: 1.1e-06
cable:
  stiffness: 5000.0
  damping: 5.0
  slack: 0.001
node:
  state_rate: 100.0
  watchdog_timeout: 0.5
