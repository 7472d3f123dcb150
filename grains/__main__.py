"""``python -m grains``: see :mod:`grains.cli`."""

import sys

from .cli import main

sys.exit(main())
