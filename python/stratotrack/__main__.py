"""``python -m stratotrack`` = the ``stratotrack`` command (see :mod:`stratotrack.cli`)."""

import sys

from .cli import main

sys.exit(main())
