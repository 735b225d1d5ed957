"""Multi-criteria optimisation of the modified seat (paper §§4.4-5): sweeps, response surfaces,
the weighted objective of eq. 21, the Pareto front on the simulator, and Table 2."""
