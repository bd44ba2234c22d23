"""Knowledge about particular shipped models that lives outside the planner: reading a plan back in
the domain's terms (never used to choose a plan)."""
