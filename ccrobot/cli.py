"""The ``ccrobot`` command: a thin dispatcher over library functions.

Exit codes: 0 success; 1 built but unusable (``check``) or a run diverged;
2 unusable input (bad file, key, value or option) or an OS-level failure
(output not writable, disk full, directory removed); 3 a bug. Errors print one
line on stderr, never a traceback.
"""

from __future__ import annotations

import argparse
import importlib
import os
import pkgutil
import sys
import warnings
from collections.abc import Sequence
from types import ModuleType

from ccrobot import commands
from ccrobot.errors import CcrobotError


def _command_modules() -> list[ModuleType]:
    mods = []
    for info in sorted(pkgutil.iter_modules(commands.__path__), key=lambda i: i.name):
        if info.name.startswith("_"):
            continue
        mods.append(importlib.import_module(f"{commands.__name__}.{info.name}"))
    return mods


class _Parser(argparse.ArgumentParser):
    """Argument parser whose usage errors raise instead of exiting with a usage dump."""

    def error(self, message: str) -> None:  # type: ignore[override]
        raise _UsageError(f"{self.prog}: {message}")


class _UsageError(Exception):
    pass


def build_parser() -> argparse.ArgumentParser:
    from ccrobot._version import __version__

    parser = _Parser(
        prog="ccrobot",
        description="Model-based control of redundantly actuated closed-chain robots.",
    )
    parser.add_argument("--version", action="version", version=f"ccrobot {__version__}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", parser_class=_Parser)
    for mod in _command_modules():
        p = sub.add_parser(mod.NAME, help=mod.HELP, description=mod.HELP)
        mod.configure(p)
        p.set_defaults(_run=mod.run)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    """Run the CLI with ``argv`` (default ``sys.argv[1:]``) and return the exit code."""
    parser = build_parser()
    try:
        args = parser.parse_args(list(argv) if argv is not None else None)
    except _UsageError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    if getattr(args, "_run", None) is None:
        parser.print_help()
        return 2
    try:
        with warnings.catch_warnings():
            warnings.showwarning = _show_warning
            return int(args._run(args))
    except CcrobotError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return exc.exit_code
    except KeyboardInterrupt:
        print("interrupted", file=sys.stderr)
        return 130
    except BrokenPipeError:  # the reader went away (`ccrobot check X | head`): stop quietly
        _silence_stdout()
        return 141
    except OSError as exc:  # an OS-level failure a command did not name itself
        if os.environ.get("CCROBOT_DEBUG"):
            raise
        print(f"error: {_os_error_line(exc)}", file=sys.stderr)
        return 2
    except Exception as exc:  # a bug: one line, the traceback only on request
        if os.environ.get("CCROBOT_DEBUG"):
            raise
        print(
            f"internal error: {type(exc).__name__}: {exc} (set CCROBOT_DEBUG=1 for the traceback and please report it)",
            file=sys.stderr,
        )
        return 3


def _silence_stdout() -> None:
    """Point stdout at the null device so the interpreter's final flush does not fail again."""
    try:
        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, sys.stdout.fileno())
        os.close(devnull)
    except (OSError, ValueError):  # no real stdout (captured): nothing to flush
        pass


def _show_warning(message, category, filename, lineno, file=None, line=None) -> None:  # noqa: ANN001
    """Warnings (e.g. a robot file's missing mesh) as one ``warning:`` line on stderr."""
    print(f"warning: {message}", file=sys.stderr if file is None else file)


def _os_error_line(exc: OSError) -> str:
    """``"<path>: <reason>; <what to do>"`` for an :class:`OSError` (no traceback)."""
    import errno

    if exc.strerror is None:  # raised with a message only
        return f"{exc} (check the paths given: they must exist and be readable and writable)"
    path = exc.filename if exc.filename is not None else "a file or directory"
    if exc.errno in (errno.ENOSPC, errno.EDQUOT):
        advice = "free disk space and run the command again"
    else:
        advice = "check that it exists and can be read and written, or choose another path"
    return f"{path}: {exc.strerror.lower()}; {advice}"


def entry_point() -> None:
    sys.exit(main())


if __name__ == "__main__":
    entry_point()
