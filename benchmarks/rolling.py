"""The general rolling engine: reduced dynamics of the disc, TIAGo and Upkie vs pin.aba of each.

Run: ``python benchmarks/rolling.py [--quick] [--json FILE]``.
"""

from common import main

if __name__ == "__main__":
    raise SystemExit(main(["rolling"], __doc__.splitlines()[0]))
