"""The printed side of the paper check: the paper's symbols, calculus and entries.

Pure functions of the paper's symbols (read by name from a context): nothing
here imports the engine or Pinocchio. Importing this package registers every
entry, in the paper's order. The order is data (a tuple), not import
statements, so that sorting imports cannot change the order of the report.
"""

import importlib

#: Entry modules, in the order their equations appear in the paper.
ENTRY_MODULES = (
    "section2",  # section 2
    "symmetry",  # section 3: the symmetry groups
    "momentum",  # section 3, Case II: momenta
    "reduced",  # section 3, Case II: reduced dynamics
    "appendix",  # appendix
)

for _name in ENTRY_MODULES:
    importlib.import_module(f"{__package__}.{_name}")
