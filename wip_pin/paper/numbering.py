r"""Where each paper entry is in the typeset paper: its equation number and section.

A reader of the PDF sees equation numbers, never LaTeX labels. The numbers are
those pdflatex gives the paper's source (numbered ``equation``, ``align`` and
``eqnarray`` rows, counted through the document; a multi-row equation carries
the number of its last row). An equation in an unnumbered display or in the
running text is located by the last number before it: "unnumbered, after (7)".
``tests/test_paper_numbering.py`` recounts every number from the LaTeX.
"""

from __future__ import annotations

#: entry id -> (equation number as typeset, section as typeset).
EQUATION_NUMBERS: dict[str, tuple[str, str]] = {
    "wheel_constraint.contact_points": ("(1)", "2 System description"),
    "wheel_constraint.left": ("(1)", "2 System description"),
    "wheel_constraint.right": ("(1)", "2 System description"),
    "wheel_constraint.lateral": ("(1)", "2 System description"),
    "constraint_eqn1": ("(2)", "2 System description"),
    "constraint_eqn2": ("(3)", "2 System description"),
    "constraint_eqn3": ("(4)", "2 System description"),
    "constraint_matrix.x": ("(5)", "2 System description"),
    "constraint_matrix.y": ("(5)", "2 System description"),
    "constraint_matrix.theta": ("(5)", "2 System description"),
    "ehresmann_connection.x": ("(12)", "2 System description"),
    "ehresmann_connection.y": ("(12)", "2 System description"),
    "ehresmann_connection.theta": ("(12)", "2 System description"),
    "lagrangian": ("(7)", "2 System description"),
    "I_theta": ("unnumbered, after (7); again as (30)", "2 System description"),
    "L_c.definition": ("unnumbered, after (7)", "2 System description"),
    "L_c": ("unnumbered, after (7)", "2 System description"),
    "L_c.a1": ("unnumbered, after (7)", "2 System description"),
    "L_c.a2": ("unnumbered, after (7)", "2 System description"),
    "L_c.a3": ("unnumbered, after (7)", "2 System description"),
    "L_c.c": ("unnumbered, after (7)", "2 System description"),
    "eq:2:1": ("(8)", "2 System description"),
    "eq:2:2": ("(9)", "2 System description"),
    "eq:2:3": ("(10)", "2 System description"),
    "curvature.formula": ("(11)", "2 System description"),
    "curvature.zero": ("unnumbered, after (12)", "2 System description"),
    "curvature.phi1phi2": ("unnumbered, after (12)", "2 System description"),
    "curvature.phi2phi1": ("unnumbered, after (12)", "2 System description"),
    "euler_lagrange.alpha": ("(13)", "2 System description"),
    "euler_lagrange.phi1": ("(13)", "2 System description"),
    "euler_lagrange.phi2": ("(13)", "2 System description"),
    "case1.invariance": ("unnumbered, after (13)", "3 Symmetries in the WIP mechanism"),
    "case2.invariance": ("unnumbered, after (15)", "3 Symmetries in the WIP mechanism"),
    "case2.tangent_lift": ("unnumbered, after (15)", "3 Symmetries in the WIP mechanism"),
    "X1.case1": ("unnumbered, after (14)", "3 Symmetries in the WIP mechanism"),
    "X2.case1": ("unnumbered, after (14)", "3 Symmetries in the WIP mechanism"),
    "X3.case1": ("unnumbered, after (14)", "3 Symmetries in the WIP mechanism"),
    "D_q.case1": ("(15)", "3 Symmetries in the WIP mechanism"),
    "S_q.case1": ("unnumbered, after (15)", "3 Symmetries in the WIP mechanism"),
    "reconstruction.case1": ("unnumbered, after (15)", "3 Symmetries in the WIP mechanism"),
    "case2.phi_sum": ("unnumbered, after (13)", "3 Symmetries in the WIP mechanism"),
    "case2.phi_mean": ("unnumbered, after (15)", "3 Symmetries in the WIP mechanism"),
    "case2.yaw_difference": ("unnumbered, after (13)", "3 Symmetries in the WIP mechanism"),
    "new_constraint.x": ("(17)", "3 Symmetries in the WIP mechanism"),
    "new_constraint.y": ("(17)", "3 Symmetries in the WIP mechanism"),
    "X1.case2": ("unnumbered, after (19)", "3 Symmetries in the WIP mechanism"),
    "X2.case2": ("unnumbered, after (19)", "3 Symmetries in the WIP mechanism"),
    "X3.case2": ("unnumbered, after (19)", "3 Symmetries in the WIP mechanism"),
    "S_q.case2": ("(20)", "3 Symmetries in the WIP mechanism"),
    "generators.case2": ("unnumbered, after (20)", "3 Symmetries in the WIP mechanism"),
    "xi_Q.case2": ("(21)", "3 Symmetries in the WIP mechanism"),
    "xi.case2": ("(22)", "3 Symmetries in the WIP mechanism"),
    "body_velocity": ("(32)", "3.1.1 Reduced Lagrangian and constrained reduced Lagrangian"),
    "body_velocity.constraint": ("(31)", "3.1.1 Reduced Lagrangian and constrained reduced Lagrangian"),
    "lagrangian2": ("(16)", "3 Symmetries in the WIP mechanism"),
    "L_c.case2": ("(18)", "3 Symmetries in the WIP mechanism"),
    "momentum_1.covector": ("(24)", "3 Symmetries in the WIP mechanism"),
    "momentum_1": ("(24)", "3 Symmetries in the WIP mechanism"),
    "momentum_2": ("(25)", "3 Symmetries in the WIP mechanism"),
    "h": ("unnumbered, after (29)", "3 Symmetries in the WIP mechanism"),
    "f_alpha": ("unnumbered, after (29)", "3 Symmetries in the WIP mechanism"),
    "p1_rate.expression": ("(26)", "3 Symmetries in the WIP mechanism"),
    "p1_rate": ("(26)", "3 Symmetries in the WIP mechanism"),
    "p2_rate.expression": ("(27)", "3 Symmetries in the WIP mechanism"),
    "p2_rate": ("(27)", "3 Symmetries in the WIP mechanism"),
    "momentum_dyn1": ("(28)", "3 Symmetries in the WIP mechanism"),
    "momentum_dyn2": ("(29)", "3 Symmetries in the WIP mechanism"),
    "theorem2.l_c": ("(33)", "3.1.1 Reduced Lagrangian and constrained reduced Lagrangian"),
    "theorem2.l": ("unnumbered, after (33)", "3.1.1 Reduced Lagrangian and constrained reduced Lagrangian"),
    "theorem2.momenta": ("(34)", "3.1.1 Reduced Lagrangian and constrained reduced Lagrangian"),
    "claim1.momentum": ("unnumbered, after (37)", "3.1.1 Reduced Lagrangian and constrained reduced Lagrangian"),
    "claim1.A": ("(36)", "3.1.1 Reduced Lagrangian and constrained reduced Lagrangian"),
    "claim1.Gamma": ("(37)", "3.1.1 Reduced Lagrangian and constrained reduced Lagrangian"),
    "nonholo_connection": ("(39)", "3.1.1 Reduced Lagrangian and constrained reduced Lagrangian"),
    "eqn:5": ("(47)", "3.1.1 Reduced Lagrangian and constrained reduced Lagrangian"),
    "theorem1.p1": ("(41)", "3.1.1 Reduced Lagrangian and constrained reduced Lagrangian"),
    "theorem1.sigma": ("(42)", "3.1.1 Reduced Lagrangian and constrained reduced Lagrangian"),
    "shape_dynamics_eqn": ("(43)", "3.1.1 Reduced Lagrangian and constrained reduced Lagrangian"),
    "eqn:8": ("(50)", "3.1.1 Reduced Lagrangian and constrained reduced Lagrangian"),
    "theorem1.l_Omega": ("unnumbered, after (44)", "3.1.1 Reduced Lagrangian and constrained reduced Lagrangian"),
    "theorem1.constraint_space": ("(45)", "3.1.1 Reduced Lagrangian and constrained reduced Lagrangian"),
    "theorem1.l_c_Omega": ("unnumbered, after (45)", "3.1.1 Reduced Lagrangian and constrained reduced Lagrangian"),
    "theorem1.l_c_p": ("unnumbered, after (45)", "3.1.1 Reduced Lagrangian and constrained reduced Lagrangian"),
    "eqn:3.ad_star": ("unnumbered, after (46)", "3.1.1 Reduced Lagrangian and constrained reduced Lagrangian"),
    "eqn:3.dl_dxi": ("unnumbered, after (46)", "3.1.1 Reduced Lagrangian and constrained reduced Lagrangian"),
    "eqn:3.dA": ("unnumbered, after (46)", "3.1.1 Reduced Lagrangian and constrained reduced Lagrangian"),
    "eqn:3": ("(46)", "3.1.1 Reduced Lagrangian and constrained reduced Lagrangian"),
    "eqn:6": ("(48)", "3.1.1 Reduced Lagrangian and constrained reduced Lagrangian"),
    "eqn:7": ("(49)", "3.1.1 Reduced Lagrangian and constrained reduced Lagrangian"),
    "u1": ("unnumbered, after (50)", "3.1.1 Reduced Lagrangian and constrained reduced Lagrangian"),
    "u2": ("unnumbered, after (50)", "3.1.1 Reduced Lagrangian and constrained reduced Lagrangian"),
    "momentum_formula1": ("(54)", "6.1 Nonholonomic momentum and reduced dynamics"),
    "general_moment": ("(55)", "6.1 Nonholonomic momentum and reduced dynamics"),
    "shape_dynamics": ("(59)", "6.1 Nonholonomic momentum and reduced dynamics"),
    "appendix.action": ("unnumbered, after (50)", "6 Appendix"),
}


def equation_number(entry_id: str) -> str:
    """The typeset equation number of an entry, e.g. "(12)" or "unnumbered, after (7)"."""
    return EQUATION_NUMBERS[entry_id][0]


def paper_section(entry_id: str) -> str:
    """The typeset section of an entry, e.g. "2 System description"."""
    return EQUATION_NUMBERS[entry_id][1]
