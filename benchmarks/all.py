"""Every benchmark in one table (the same as ``wip-pin bench``).

Run: ``python benchmarks/all.py [--quick] [--json FILE]``.
"""

from common import main

from wip_pin.bench.suite import GROUPS

if __name__ == "__main__":
    raise SystemExit(main(list(GROUPS), __doc__.splitlines()[0]))
