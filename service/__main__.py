"""``python -m service``: start the API (see ``service.cli``)."""

from .cli import main

if __name__ == "__main__":  # not when a compute process is spawned from it
    main()
