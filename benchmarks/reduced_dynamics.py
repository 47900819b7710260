"""Reduced dynamics of one state against pin.aba on the same 6-DoF model (target <= 2x; floor: pin.forwardDynamics).

Run: ``python benchmarks/reduced_dynamics.py [--quick] [--json FILE]``.
"""

from common import main

if __name__ == "__main__":
    raise SystemExit(main(["reduced"], __doc__.splitlines()[0]))
