"""``python -m wip_pin``: the ``wip-pin`` command line."""

import sys

from wip_pin.cli import main

sys.exit(main())
