"""Import the entry modules in the paper's order: importing registers their entries.

The order is data (a tuple), not import statements, so that sorting imports
cannot change the order of the report.
"""

import importlib

#: Entry modules, in the order their equations appear in the paper.
ENTRY_MODULES = (
    "entries_section2",  # section 2
    "entries_symmetry",  # section 3: the symmetry groups
    "entries_momentum",  # section 3, Case II: momenta
    "entries_reduced",  # section 3, Case II: reduced dynamics
    "entries_appendix",  # appendix
)

for _name in ENTRY_MODULES:
    importlib.import_module(f"{__package__}.{_name}")
