"""``python -m service``: start the API (see ``service.server.cli``)."""

from service.server.cli import main

if __name__ == "__main__":  # not when a compute process is spawned from it
    main()
