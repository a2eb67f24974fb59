"""The `frictionlab` Typer app, how every command reports bad input, and the entry point.

Every `UserError` (bad file, bad value, unknown key, unreadable result) becomes one line per
problem on stderr and exit status 2; a Ctrl-C is one line and exit status 130; a diverged run is a
result, not an error.
"""

from __future__ import annotations

import ast
import difflib
import functools
import importlib
import importlib.util
import logging
import sys
import time
from pathlib import Path
from typing import Annotated, Any

import typer

import frictionlab
from frictionlab.base import interrupt, jsonlog
from frictionlab.base.errors import UserError
from frictionlab.base.events import emit
from frictionlab.base.formatting import clip, listed
from frictionlab.base.jsonlog import late

MAX_ERROR_LINES, MAX_ERROR_LINE = 20, 1000  # what one error may print, at most

log = logging.getLogger("frictionlab.cli")


def _argument_type(self, ctx):
    return None if self.metavar else _typer_argument_type(self, ctx)


# typer prints an argument's type beside its metavar ("SCENARIO <path>"): the metavar says it
_typer_argument_type = typer.core.TyperArgument.display_type_rich
typer.core.TyperArgument.display_type_rich = _argument_type  # type: ignore[method-assign]

SETTINGS: dict[str, Any] = {
    "pretty_exceptions_enable": False,
    "rich_markup_mode": None,  # plain help: FLOAT and PATH=VALUE, never <bool> or <list[str]>
    "context_settings": {"help_option_names": ["-h", "--help"], "max_content_width": 100},
}
# Every command is the module of its name in this package (`list` is listing.py), imported when the
# command runs: `frictionlab run` imports what a run needs and not matplotlib, pandas or rerun.
COMMANDS = {
    name: name
    for name in (
        "compare",
        "estimate",
        "identify",
        "plot",
        "report",
        "run",
        "runs",
        "schema",
        "show",
        "sweep",
        "tune",
        "validate",
        "verify",
        "view",
    )
} | {"list": "listing"}


def command_app() -> typer.Typer:
    """The Typer app of one command's module, which declares the command on it."""
    return typer.Typer(**SETTINGS)


def _docstring(module: str) -> str:
    """The help of the command in frictionlab.cli.`module`, read from its source (its docstring),
    so that `frictionlab --help` lists every command without importing any."""
    spec = importlib.util.find_spec(f"{__package__}.{module}")
    assert spec is not None and spec.origin is not None
    tree = ast.parse(Path(spec.origin).read_text(encoding="utf-8"))
    for node in tree.body:
        if isinstance(node, ast.FunctionDef) and any(
            "command" in ast.unparse(d) for d in node.decorator_list
        ):
            return ast.get_docstring(node) or ""
    return ""


GLOBAL_OPTIONS = ("--log",)  # frictionlab's own options that take a value


def hoisted(args: list[str]) -> list[str]:
    """`args` with frictionlab's own options (`--log FILE`, `--log=FILE`) moved in front of the
    command when they are written after it, as users write every other option
    (`frictionlab run x.yaml --log run.jsonl`); nothing after a `--` is touched."""
    command = next((i for i, a in enumerate(args) if a in COMMANDS), None)
    if command is None:
        return args
    front, rest, i = list(args[:command]), [], command
    while i < len(args):
        a = args[i]
        if a == "--":
            rest += args[i:]
            break
        name = a.split("=", 1)[0]
        if name in GLOBAL_OPTIONS:
            takes = 1 if "=" in a or i + 1 >= len(args) else 2
            front += args[i : i + takes]
            i += takes
            continue
        rest.append(a)
        i += 1
    return front + rest


class Commands(typer.core.TyperGroup):
    """The root group: a command's module is imported when that command is asked for; the
    listing of `frictionlab --help` shows each one's help from its source instead."""

    listing = False

    def list_commands(self, ctx) -> list[str]:
        return sorted(COMMANDS)

    def get_command(self, ctx, cmd_name: str):
        module = COMMANDS.get(cmd_name)
        if module is None:
            return None
        if self.listing:
            return typer.core.TyperCommand(cmd_name, help=_docstring(module))
        # a plugin-style load: the command's module, when (and only when) it runs
        return typer.main.get_command(importlib.import_module(f"{__package__}.{module}").app)

    def parse_args(self, ctx, args: list[str]) -> list[str]:
        return super().parse_args(ctx, hoisted(args))

    def resolve_command(self, ctx, args):
        try:
            return super().resolve_command(ctx, args)
        except Exception as error:  # click's UsageError (vendored by typer: matched by name)
            # typer suggests from the commands already built, which a lazy group has none of
            if any(c.__name__ == "UsageError" for c in type(error).__mro__) and args:
                close = difflib.get_close_matches(args[0], COMMANDS)
                message = error.message.rstrip(".")
                if close and "Did you mean" not in message:
                    error.message = f"{message}. Did you mean {', '.join(map(repr, close))}?"
            raise

    def format_help(self, ctx, formatter) -> None:
        self.listing = True
        try:
            super().format_help(ctx, formatter)
        finally:
            self.listing = False


app = typer.Typer(
    cls=Commands,
    no_args_is_help=False,
    help="Friction compensation when only the position is measured: run, inspect and compare the "
    "Mitsunaga & Matsuo 2008 compensator and the velocity estimators it can use.",
    **SETTINGS,
)


def err(message: str) -> None:
    """One line to stderr (progress, notes, warnings: never results); with `--log -`, whose
    stderr is JSON lines for a program to read, a `message` event instead."""
    if jsonlog.on_stderr():
        emit(log, "message", text=message)
        return
    typer.echo(message, err=True)


def user_errors(command):
    """Turn a UserError raised by `command` into its message on stderr and its exit status (2);
    a Ctrl-C into one line and 130. The log (--log) records an error and how the command ended."""

    @functools.wraps(command)
    def wrapper(*args, **kwargs):

        started, status = time.perf_counter(), 0
        try:
            return command(*args, **kwargs)
        except UserError as error:
            status = error.exit_code
            emit(log, "error", message=str(error), exit_status=status)
            # the messages clip what they echo; this bounds any that does not
            if not jsonlog.on_stderr():  # there, the error event says it
                for line in listed(str(error).splitlines(), MAX_ERROR_LINES, "more problems"):
                    err(f"error: {clip(line, MAX_ERROR_LINE)}")
            raise typer.Exit(status) from None
        except KeyboardInterrupt:
            status = 130
            emit(log, "error", message="interrupted", exit_status=status)
            raise typer.Exit(interrupt.say()) from None
        except typer.Exit as exit_:
            status = exit_.exit_code
            raise
        except BaseException as error:  # a bug: the traceback follows, the log says so first
            status = 1
            emit(log, "error", message=f"{error.__class__.__name__}: {error}", exit_status=1)
            raise
        finally:
            emit(
                log,
                "command_finished",
                command=command.__name__.rstrip("_"),
                exit_status=status,
                seconds=time.perf_counter() - started,
            )

    return wrapper


def _version(value: bool) -> None:
    if value:
        typer.echo(f"frictionlab {frictionlab.__version__}")
        raise typer.Exit()


@app.callback(invoke_without_command=True)
def root(
    ctx: typer.Context,
    version: Annotated[
        bool,
        typer.Option(
            "--version", callback=_version, is_eager=True, help="Print the version and exit."
        ),
    ] = False,
    log_to: Annotated[
        str | None,
        typer.Option(
            "--log",
            metavar="FILE",
            envvar="FRICTIONLAB_LOG",
            show_envvar=True,
            help="Append what the command does to FILE as JSON lines, one event a line "
            "(- for stderr; docs/logging.md).",
        ),
    ] = None,
) -> None:
    """Friction compensation when only the position is measured: run, inspect and compare the
    Mitsunaga & Matsuo 2008 compensator and the velocity estimators it can use."""
    if ctx.invoked_subcommand is None:  # bare `frictionlab`: the help, and success
        typer.echo(ctx.get_help())
        raise typer.Exit()
    _start_log(ctx, log_to)


def _start_log(ctx: typer.Context, target: str | None) -> None:
    """Open the --log (before the command does anything; one line and exit 2 if it cannot be
    written) and record the command's start."""
    jsonlog.reset()
    if not target:
        return
    try:
        jsonlog.start(target)
    except UserError as error:
        source = ctx.get_parameter_source("log_to")
        given = " (the FRICTIONLAB_LOG variable)" if source and source.name == "ENVIRONMENT" else ""
        err(f"error: {error}{given}")
        raise typer.Exit(2) from None
    ctx.call_on_close(_stop_log)

    # deferred: the versions import numba and h5py, which `--help` and `list` need not load
    from frictionlab.store.provenance import versions

    emit(
        log,
        "command_start",
        command=ctx.invoked_subcommand,
        argv=["frictionlab", *sys.argv[1:]],
        cwd=str(Path.cwd()),
        versions=versions(),
    )


def _stop_log() -> None:
    """Close the --log; if writing it failed (a full disk), say so in one line, once."""
    failed = jsonlog.failure()
    jsonlog.stop()
    if failed:
        err(f"warning: {failed}")


def main() -> int:
    """The `frictionlab` command; a usage error (a missing argument, an unknown option or
    command) is one line and exit status 2, as every other bad input is."""
    try:
        code = app(prog_name="frictionlab", standalone_mode=False)
    except typer.Exit as exit_:
        return exit_.exit_code
    except (typer.Abort, KeyboardInterrupt):  # Ctrl-C outside a command
        return interrupt.say()
    except Exception as error:
        # click's UsageError (typer vendors click: matched by name, not import)
        if not any(c.__name__ == "UsageError" for c in type(error).__mro__):
            raise
        ctx = getattr(error, "ctx", None)
        command = ctx.command_path if ctx is not None else "frictionlab"
        message = clip(error.format_message(), MAX_ERROR_LINE)  # type: ignore[attr-defined]
        err(f"error: {command}: {message} (see {command} --help)")

        late(log, "error", message=f"{command}: {message}", exit_status=2)
        return 2
    return code if isinstance(code, int) else 0


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
