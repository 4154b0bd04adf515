"""Experiments over the simulator: one run, planners compared, the paper reproduced, sweeps
(locally or on Ray), all producing the rows of one schema (``metrics``)."""
