"""The printed side of the paper check: the paper's symbols, calculus and entries.

Pure functions of the paper's symbols (read by name from a context): nothing
here imports the engine or Pinocchio. Importing this package registers every
entry, in the paper's order. The order is data (a tuple), not import
statements, so that sorting imports cannot change the order of the report.
"""

import importlib

#: Entry modules, in the order their equations appear in the paper.
ENTRY_MODULES = (
    "section2_kinematics",  # section 2: rolling constraints, Ehresmann connection
    "section2_dynamics",  # section 2: Lagrangians, curvature, equations of motion
    "symmetry",  # section 3: the symmetry groups
    "momentum",  # section 3, Case II: momenta
    "reduced_connection",  # section 3, Case II: Theorem 2, Claim 1
    "reduced_dynamics",  # section 3, Case II: Theorem 1, shape dynamics, inputs
    "appendix",  # appendix
)

for _name in ENTRY_MODULES:
    importlib.import_module(f"{__package__}.{_name}")
