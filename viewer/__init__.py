"""Meshcat replay of WIP trajectories (installed as ``wip_pin.viewer``)."""
