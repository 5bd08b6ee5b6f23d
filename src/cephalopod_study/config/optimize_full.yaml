# The full-size problem (docs/OPTIMIZE.md, "The full-size run"; `make optimize-full`): the prototype's mantle,
# wall and crank optimised for the cost of transport over 0.8-1.3 pps at the prototype's inner volume.
#   optimize --config src/cephalopod_study/config/optimize_full.yaml --workers 2
# 300 designs searched at 15 nodes, the best three confirmed at 63 beside the prototype and the paper's
# modified morphology. The inner volume is fixed by construction: the cylinder length is solved per design for
# the prototype's 339 mL at rest, the apex opening keeping its polar angle. The added mass is held in kg
# (added_mass: budget; docs/MODEL.md, "Added mass of a changed design"), so a thinner wall does not also
# lighten the inner water. Paths are relative to this file; SI units.
shell: ../../cephalopod_sim/config/prototype.yaml
drive: ../../cephalopod_driver/config/driver.yaml
compare:
  modified: ../../cephalopod_sim/config/modified.yaml   # the paper's modified morphology (sec. 7.1)
pulse_rates: [0.8, 1.05, 1.3]      # 1/s; the voltage of each run is root-found
variables:
  shell.geometry.sphere_radius: [0.027, 0.036]     # m (the prototype's 31 mm, the modified's 36 mm)
  shell.material.half_thickness: [0.0015, 0.0025]  # m, half the wall (the prototype's 2 mm)
  shell.material.young_modulus: [45e3, 80e3]       # Pa (the calibrated 60 kPa)
  drive.crank.max_stroke: [0.016, 0.028]           # m, crank stroke (the prototype's 22 mm)
  shell.geometry.band_end: [0.085, 0.110]          # m, the band's last attachment (the prototype's 109 mm;
                                                   # at most the profile's length, 113 mm at R = 36 mm)
fixed_volume: {solve: shell.geometry.cylinder_length, within: [0.0, 0.3], keep_apex_angle: true}
added_mass: budget
objectives: [cost_of_transport]    # the mean over the pulse rates
constraints:
  inner_volume: [330e-6, 350e-6]   # m^3 at rest (met by construction; kept as a check)
  current_rms: 1.24                # A, the RE 25's nominal (continuous) current
  max_tension: 80.0                # N, the cable bundle
  min_band_radius: 0.004           # m, no wall contact at maximum contraction
search: {sampler: tpe, trials: 300, batch: 2, seed: 0, startup_trials: 20}
evaluation:
  n_nodes: 15                      # the search's fidelity (the confirmation's Kendall tau checks the ranking)
  confirm_nodes: 63
  confirm_best: 3
  periodic_tolerance: 0.002
  window_pulses: 4
  min_duration: 10.0
  max_duration: 70.0
  probe_settle: 3.0
sensitivity: {trajectories: 10, levels: 4, n_nodes: 12, seed: 0}   # Morris: 60 designs at 12 nodes
output: ../../../runs/optimize_full   # git-ignored
