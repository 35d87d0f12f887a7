"""The reasoning: the sandboxed CLIPS rule engine, fusion, Schank scripts, the actions planner, the interface."""
