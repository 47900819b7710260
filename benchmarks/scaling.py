"""Scaling: the check's cost per state as the number of states grows.

Run: ``python benchmarks/scaling.py [--quick] [--json FILE]``.
"""

from common import main

if __name__ == "__main__":
    raise SystemExit(main(["scaling"], __doc__.splitlines()[0]))
