"""Planning engines. ``explicit`` is the QSIM state-space engine (the paper's planner, our reference)."""
