"""``python -m service``: start the API (see ``service.cli``)."""

from .cli import main

main()
