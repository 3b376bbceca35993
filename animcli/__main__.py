"""``python -m animcli``: the command line, as the ``animcli`` script runs it."""

from .cli import main

main()
