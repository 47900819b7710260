"""Simulation of one run, module by concept.

``system`` (what is integrated: the :class:`~wip_pin.simulation.system.ReducedSystem`
protocol and the Pinocchio system), ``control`` (one torque law per controller),
``closed_loop`` (the one integrated field), ``integrators`` (RK4, DOP853, the
ground as the end of a run), ``sampling`` (the trajectory's arrays),
``invariants``, ``simulate`` (the pipeline), ``scenarios``, ``second_model``
(the paper's corrected Case II system, the simulation's only use of the
paper), ``trajectory`` (files) and ``plotting``.
"""
