"""`tune`: CMA-ES over each controller's tunable gains, the whole closed loop in C as the
evaluation, one cost and one budget for every law, held-out evaluation (docs/tuning.md)."""
