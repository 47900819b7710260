"""The multibody engine: coordinates, the Pinocchio model, rolling constraints and reduced dynamics.

Nothing here imports the paper, the simulation or the viewer.
"""
