"""``python -m wip_pin``: the ``wip-pin`` command line."""

import sys

from .cli import main

sys.exit(main())
