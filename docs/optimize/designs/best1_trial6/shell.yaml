# best1_trial6: design of trial 6 of `optimize --config src/cephalopod_study/config/optimize_example.yaml --workers 2 --fresh` (2026-12-22 07:28 UTC), problem b6c6e7e9dab4e0a0
# Start file: prototype.yaml
description: optimised from prototype.yaml (best1_trial6)
geometry:
  kind: hemisphere_cylinder
  sphere_radius: 0.031
  cylinder_length: 0.092
  profile_length: 0.138
  band_start: 0.029
  band_end: 0.10636802100526932
material:
  density: 1070.0
  young_modulus: 60000.0
  poisson_ratio: 0.49
  half_thickness: 0.0016029513298721435
  shear_viscosity: 1350.0
  hoop_strain: biot
fluid:
  water_density: 1000.0
  drag_coefficient: 0.5
  added_mass_coefficient: 6.0
  nozzle_loss_coefficient: 0.8
  nozzle_area: 0.00020106192982974675
  refill_thrust_share: 0.88
actuation:
  mode: tension
  cable_stiffness: 5000.0
numerics:
  n_nodes: 63
nominal_drive:
  tension_amplitude: 50.4
  stroke_amplitude: 0.012
  pulse_rate: 1.12
calibration:
  targets: 130 +/- 5 mL per pulse at 1.12 pps in steady state; positive mean speed
    of a few cm/s at 0.87, 1.12, 1.22 pps
  method: 'python -m cephalopod_sim.shell.calibrate <this file> --viscosities 800,1200,1300,1350,1400,1600
    --duration 40. E, nu, h, C_d, C_f, A_n, refill share fixed as above, B = 6 fixed
    from the mass budget. For each shear viscosity the amplitude F0 is bisected for
    a steady 130 mL contraction at 1.12 pps (63 nodes, tension set every 1 ms), then
    the steady mean speed (mean of the last 3 cycles of a 40 s run) is evaluated at
    the three pulse rates with the same F0. upsilon sets the refill time and with
    it the balance of the forward (contraction) and backward (refill) jet impulses:
    800 Pa s swims backwards (-1.55 cm/s at 1.12 pps), 1600 Pa s at 12.2 cm/s; 1350
    Pa s is kept (all three rates forward, a few cm/s). Table of all candidates: docs/MODEL.md.

    '
  vehicle: 'Stage 2 (docs/MODEL.md): coupled to the motor-driven crank of cephalopod_driver
    at constant voltage, fluid.refill_thrust_share = 0.88 (1.0 swims backwards, -7.9
    cm/s at 1.12 pps) and the crank stroke (22 mm, driver.yaml) give 131.2 mL at 1.12
    pps (8.670 V) and +3.6, +9.4, +11.6 cm/s at 0.87, 1.12, 1.22 pps. The stage-1
    figures below were obtained with the refill share at 1.0.

    '
  results_63_nodes: '0.87 pps: 134.6 mL, +1.08 cm/s; 1.12 pps: 130.4 mL, +6.61 cm/s;
    1.22 pps: 128.6 mL, +9.96 cm/s (40 s runs; 70 s runs agree to 0.03 cm/s; 125 and
    250 nodes within 0.05 %).

    '
  green_law_evidence: 'With the paper''s Green hoop strain (hoop force peaks at r/r0
    = 1/sqrt(3)) and these parameters, a slow tension ramp (0 to 40 N in 20 s) snaps
    through the axis at F = 24.3 N after 103 mL (22 N) -> 143 mL (24 N). 130 mL per
    pulse at 1.12 pps needs F0 = 28.6 N, above that static limit load: it is reached
    only because the viscosity delays the collapse, and the same pulse gives 156 mL
    at 0.87 pps; F0 = 30 N goes through the axis at 0.87 pps. Hence hoop_strain: biot
    (e22 = r/r0 - 1, no softening) is the default; hoop_strain: green stays selectable.

    '
