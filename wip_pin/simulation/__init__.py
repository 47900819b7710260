"""Simulation: closed loop, integrators, controllers, scenarios, the second model, trajectories and plots."""
