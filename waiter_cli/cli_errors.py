"""The command line's plumbing. One line per mistake: ``guarded`` turns waiter's own ``UserError``
inside a command into ``error: ...`` and exit 2, and ``run`` does the same for Click's usage
errors (an unknown option, a bad value, a missing argument), which Typer would print as a
several-line Usage/Error box; and ``--version``. Light imports only: ``waiter --help`` must stay instant."""

from __future__ import annotations

import functools
import sys

import typer


def err(msg: str, code: int = 2):
    """``error: msg`` on stderr, then exit with ``code``."""
    typer.echo(f"error: {msg}", err=True)
    raise typer.Exit(code)


def guarded(fn):
    """Turn UserError into one line on stderr and exit code 2; an interrupted run
    (``Interrupted``) into its message and 128 + the signal (130 SIGINT, 143 SIGTERM)."""

    @functools.wraps(fn)
    def wrapper(*args, **kwargs):
        from waiter_cli.errors import Interrupted, UserError

        try:
            return fn(*args, **kwargs)
        except UserError as exc:
            err(str(exc), exc.exit_code)
        except Interrupted as exc:
            typer.echo(str(exc), err=True)
            raise typer.Exit(exc.exit_code) from None

    return wrapper


def print_version(value: bool) -> None:
    """The eager ``--version`` option: ``waiter <version>``, exit 0."""
    if value:
        from waiter_cli.version import __version__

        typer.echo(f"waiter {__version__}")
        raise typer.Exit(0)


def usage_line(exc) -> str:
    """A Click ``UsageError`` as one line: ``error: <command>: <what is wrong>``, with Click's
    hint (``(Possible options: --trials)``) kept on it."""
    command = exc.ctx.command_path if exc.ctx is not None else "waiter"
    msg = " ".join(exc.format_message().split())
    if len(msg) > 1 and msg[0].isupper() and msg[1].islower():
        msg = msg[0].lower() + msg[1:]
    return f"error: {command}: {msg}"


def run(app, prog_name: str = "waiter") -> None:
    """Run the Typer ``app`` and exit: help (also for a command given without arguments) on
    stdout with 0, a usage error as one line on stderr with 2, else the command's exit code."""
    import importlib

    errors = importlib.import_module(typer.BadParameter.__module__)  # click's, or the copy in typer >= 0.26
    no_args = getattr(errors, "NoArgsIsHelpError", ())  # click >= 8.2; older click prints help and exits 0
    try:
        rv = app(standalone_mode=False, prog_name=prog_name)
    except no_args as exc:
        help_text = exc.ctx.get_help()  # Typer's rich help prints itself and returns ""
        if help_text:
            typer.echo(help_text)
        sys.exit(0)
    except errors.UsageError as exc:  # also BadParameter, NoSuchOption, MissingParameter
        typer.echo(usage_line(exc), err=True)
        sys.exit(2)
    except errors.ClickException as exc:  # e.g. FileError: one line too
        typer.echo(f"error: {' '.join(exc.format_message().split())}", err=True)
        sys.exit(exc.exit_code)
    except typer.Abort:
        typer.echo("aborted", err=True)
        sys.exit(1)
    sys.exit(rv if isinstance(rv, int) else 0)
