"""Import the entry modules in the paper's order: importing registers their entries."""

from . import (
    entries_appendix,  # noqa: F401  (appendix)
    entries_momentum,  # noqa: F401  (section 3, Case II: momenta)
    entries_reduced,  # noqa: F401  (section 3, Case II: reduced dynamics)
    entries_section2,  # noqa: F401  (section 2)
    entries_symmetry,  # noqa: F401  (section 3: the symmetry groups)
)
