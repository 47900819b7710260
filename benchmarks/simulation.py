"""10 s of closed-loop simulation at 1 kHz with RK4 (target <= 0.5 s and <= 3x the corrected Case II run).

Run: ``python benchmarks/simulation.py [--quick] [--json FILE]``.
"""

from common import main

if __name__ == "__main__":
    raise SystemExit(main(["simulation"], __doc__.splitlines()[0]))
