"""`python -m frictionlab` is the `frictionlab` command."""

from frictionlab.cli import main

main()
