"""GPSR trials: commands drawn in an arena's words, each carried out from a fresh episode
set up for it, and scored against what is true in the simulation."""
