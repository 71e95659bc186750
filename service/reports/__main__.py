"""``python -m service.reports``: the report command (see ``service.reports.cli``)."""

import sys

from .cli import main

sys.exit(main())
