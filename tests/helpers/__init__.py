"""Helpers shared by the test modules (robots, URDF edits, trajectories, processes, browsers)."""
