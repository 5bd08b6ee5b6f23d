# The committed example (docs/optimize/, `make optimize-example`): the prototype's mantle and crank optimised
# for the cost of transport over the pulse-rate range, at the prototype's inner volume.
#   optimize --config src/cephalopod_study/config/optimize_example.yaml
# REDUCED to fit a shared 2-core machine: 3 variables that keep the rest profile (so the inner volume stays at
# the prototype's 339 mL; the band below checks it), the two ends of the 0.8-1.3 pps range, 16 designs at
# 21 nodes, the best confirmed at 63, a Morris screening at 12. The full-size problem is the same file with more variables (geometry),
# more pulse rates and search.trials: 300 (docs/OPTIMIZE.md, "Budget").
# Paths are relative to this file; SI units.
shell: ../../cephalopod_sim/config/prototype.yaml
drive: ../../cephalopod_driver/config/driver.yaml
compare:
  modified: ../../cephalopod_sim/config/modified.yaml   # the paper's modified morphology (sec. 7.1)
pulse_rates: [0.8, 1.3]            # 1/s, the range's ends; the voltage of each run is root-found
variables:
  drive.crank.max_stroke: [0.016, 0.028]       # m, crank stroke (2 x pin radius; the prototype's 22 mm)
  shell.material.half_thickness: [0.0015, 0.003]   # m, half the wall thickness (the prototype's 2 mm)
  shell.geometry.band_end: [0.090, 0.125]      # m, arc length of the band's last attachment (109 mm)
added_mass: coefficient            # the paper's eq. 13 (B fixed: the added mass scales with the wall). The best
                                   # design under added_mass: budget (held in kg) gives 1.420 against 1.441
                                   # (docs/OPTIMIZE.md, "The committed example"); optimize_full.yaml uses budget
objectives: [cost_of_transport]    # the mean over the pulse rates
constraints:
  inner_volume: [330e-6, 350e-6]   # m^3 at rest: the prototype's 339 mL (the paper kept 340 mL)
  current_rms: 1.24                # A, the RE 25's nominal (continuous) current
  max_tension: 80.0                # N, the cable bundle
  min_band_radius: 0.004           # m, no wall contact at maximum contraction
search: {sampler: tpe, trials: 16, batch: 2, seed: 0, startup_trials: 6}
sensitivity: {objective: mean_speed, trajectories: 20, levels: 4, n_nodes: 12, seed: 0}
                                   # Morris screening of the mean speed (the cost of transport has no value
                                   # where a design swims backwards): 80 designs at 12 nodes
evaluation:
  n_nodes: 21                      # the search's fidelity
  confirm_nodes: 63                # the shell configs' resolution
  confirm_best: 2
  periodic_tolerance: 0.002        # window-to-window change of the mean speed that ends a run
  window_pulses: 4
  min_duration: 10.0
  max_duration: 70.0               # s, as the paper study
  probe_settle: 3.0
output: ../../../docs/optimize
