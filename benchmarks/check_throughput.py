"""Throughput of the paper check, every entry and reading, in states per second (target >= 20,000).

Run: ``python benchmarks/check_throughput.py [--quick] [--json FILE]``.
"""

from common import main

if __name__ == "__main__":
    raise SystemExit(main(["check"], __doc__.splitlines()[0]))
