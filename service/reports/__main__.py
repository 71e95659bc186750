"""``python -m service.reports``: the report command (see ``service.reports.cli``)."""

import sys

from service.reports.cli import main

sys.exit(main())
