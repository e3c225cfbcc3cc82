"""Analyses beyond the paper: comparison tables, the beyond and the realistic computations.

May import :mod:`reports.paper` and every layer below it.

- :mod:`reports.analyses.comparison_tables`: torque, robustness, tuning, small-signal gains,
  feasibility, the fuzzy controllers against the baselines;
- :mod:`reports.analyses.beyond`: the chattering-free retuning, perturbed robots, computed
  torque;
- :mod:`reports.analyses.realistic`: every controller under every plant condition.
"""
