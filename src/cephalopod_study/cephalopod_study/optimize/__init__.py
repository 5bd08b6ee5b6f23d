"""``optimize``: the vehicle's design searched for efficiency, speed or cost of transport (docs/OPTIMIZE.md).

problem (the YAML: start design, variables, objectives, constraints),
evaluate (one run until its pulses are periodic, the run cache), design
(objectives and constraints of a design), search (optuna, batches on the
study's executors, resume), confirm (multi-fidelity), configs (a design's
YAMLs), report (figures, report.md), cli (the command).
"""
