"""``python -m railmbs`` runs the command-line interface."""

from .cli import main

main()
