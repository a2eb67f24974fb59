"""The `frictionlab` command: thin commands over the library, one module each.

Every `UserError` (bad file, bad value, unknown key, unreadable result) becomes one line per
problem on stderr and exit status 2; a diverged run is a result, not an error.
"""

from __future__ import annotations

import functools
import json
import sys

import typer

from frictionlab.errors import UserError

app = typer.Typer(
    add_completion=False,
    no_args_is_help=True,
    pretty_exceptions_enable=False,
    help="Friction compensation when only the position is measured: run, inspect "
    "and compare the Mitsunaga & Matsuo 2008 compensator and its estimators.",
)


def user_errors(command):
    """Turn a UserError raised by `command` into its message on stderr and exit status 2."""

    @functools.wraps(command)
    def wrapper(*args, **kwargs):
        try:
            return command(*args, **kwargs)
        except UserError as err:
            for line in str(err).splitlines():
                typer.echo(f"error: {line}", err=True)
            raise typer.Exit(err.exit_code) from None
        except KeyboardInterrupt:
            typer.echo(
                "interrupted: files already saved are complete; none is left half-written", err=True
            )
            raise typer.Exit(130) from None

    return wrapper


def err(message: str) -> None:
    typer.echo(message, err=True)


def echo_json(data) -> None:
    """`data` as one line of strict JSON: a NaN or an infinity (a metric of a run that blew up)
    is null, as JSON has neither."""
    from frictionlab.formatting import jsonable

    typer.echo(json.dumps(jsonable(data), allow_nan=False))


def table(head: list[str], body: list[list[str]], left: tuple[int, ...] = (0,)) -> str:
    """A plain-text table: columns in `left` aligned left, the others (numbers) right."""
    widths = [max(len(r[i]) for r in [head] + body) for i in range(len(head))]

    def line(row):
        return "  ".join(
            c.ljust(w) if i in left else c.rjust(w) for i, (c, w) in enumerate(zip(row, widths))
        ).rstrip()

    return "\n".join([line(head), line(["-" * w for w in widths])] + [line(r) for r in body])


_registered = False


def register() -> typer.Typer:
    """Add every subcommand to `app` (once) and return it."""
    global _registered
    if not _registered:
        from frictionlab.cli import compare, estimate, listing, run, show, validate, view

        for module in (run, validate, show, listing, compare, estimate, view):
            module.register(app)
        _registered = True
    return app


def main() -> int:
    """The `frictionlab` command; a usage error (a missing argument, an unknown option or
    command) is one line and exit status 2, as every other bad input is."""
    register()
    try:
        code = app(prog_name="frictionlab", standalone_mode=False)
    except typer.Exit as exit_:
        return exit_.exit_code
    except typer.Abort:  # Ctrl-C outside a command
        typer.echo("interrupted", err=True)
        return 130
    except Exception as err:
        # click's UsageError (typer vendors click in some versions: matched by name, not import)
        if not any(c.__name__ == "UsageError" for c in type(err).__mro__):
            raise
        ctx = getattr(err, "ctx", None)
        command = ctx.command_path if ctx is not None else "frictionlab"
        typer.echo(f"error: {command}: {err.format_message()} (see {command} --help)", err=True)
        return 2
    return code if isinstance(code, int) else 0


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
