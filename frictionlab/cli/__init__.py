"""The `frictionlab` command: thin commands over the library, one module each.

`app` (frictionlab.cli.app) is the Typer application; importing this package declares every
command on it. `main` is the console entry point.
"""

from frictionlab.cli import (  # noqa: F401  (each declares its command)
    compare,
    estimate,
    listing,
    plot,
    report,
    run,
    runs,
    schema,
    show,
    sweep,
    validate,
    verify,
    view,
)
from frictionlab.cli.app import app, main

__all__ = ["app", "main"]
