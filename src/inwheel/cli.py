"""The ``inwheel`` command line. It parses, calls the public API and presents: no numerics here.

Sub-commands live one group per module in :mod:`inwheel.commands`; each module defines
``register(subparsers)`` which adds its parsers and sets ``func`` (``args -> int``) on them.
They are discovered automatically, so adding a command group touches no shared file.

The library names fields in its errors, never flags; a parser maps the fields it feeds
from flags with ``set_defaults(field_flags={"bore": "--bore"})`` and :func:`main` prints
the flag (:func:`field_as_flag`).

Whatever the input or the fault, :func:`main` ends with one line on stderr, never a traceback:
exit 2 for what the user can fix (a bad flag or field, a missing or unreadable file, an output
path that cannot be written), 1 for a solver failure, 130 for Ctrl-C. A bad flag value that
argparse rejects is one line too (not the usage block). An exception of no known kind is
reported as an internal error in one line; ``-vv`` shows its traceback.
"""

from __future__ import annotations

import argparse
import importlib
import logging
import pkgutil
import sys
from collections.abc import Mapping, Sequence
from typing import NoReturn

from inwheel import __version__
from inwheel.errors import InputError, InwheelError, MissingDependencyError

#: fields of shared library helpers that every command feeds from the same flag
#: (:func:`inwheel.plot.save_figure` names its file ``plot``)
COMMON_FIELD_FLAGS: Mapping[str, str] = {"plot": "--plot"}


def field_as_flag(exc: InputError, flags: Mapping[str, str]) -> InputError:
    """``exc`` naming the flag ``flags[exc.field]`` instead of the field (same class, same
    message); ``exc`` itself when its field is not in ``flags``."""
    flag = flags.get(exc.field) if exc.field else None
    if flag is None:
        return exc
    text = str(exc)
    prefix = f"{exc.field}: "
    # built by hand, not copy.copy: a library that registers exception pickling (copyreg)
    # can make a copy share the original's state
    new = type(exc).__new__(type(exc))
    new.__dict__.update(exc.__dict__)
    new.field = flag
    new.args = (f"{flag}: {text.removeprefix(prefix)}",)
    new.__traceback__ = exc.__traceback__
    return new


class _Parser(argparse.ArgumentParser):
    """An argument parser whose errors are one line (the prog, the error, where the help is)
    instead of the usage block; sub-parsers are of this class too."""

    def error(self, message: str) -> NoReturn:
        self.exit(2, f"{self.prog}: error: {message} (see '{self.prog} --help')\n")


def build_parser() -> argparse.ArgumentParser:
    parser = _Parser(
        prog="inwheel",
        description=(
            "Design, analyse and optimize compliant in-wheel suspensions: flexible springs "
            "between a wheel's hub and rim. Units: mm, N, MPa, degrees."
        ),
        epilog="Run 'inwheel COMMAND --help' for the options of one command.",
    )
    parser.add_argument("--version", action="version", version=f"inwheel {__version__}")
    parser.add_argument("-v", "--verbose", action="count", default=0,
                        help="more log output (-vv for debug)")
    sub = parser.add_subparsers(title="commands", metavar="COMMAND")
    import inwheel.commands as commands_pkg

    # the wheel commands (check, analyze, import) first, then the others alphabetically
    mods = sorted(pkgutil.iter_modules(commands_pkg.__path__),
                  key=lambda m: (m.name != "wheel", m.name))
    for info in mods:
        if info.name.startswith("_"):
            continue
        module = importlib.import_module(f"inwheel.commands.{info.name}")
        module.register(sub)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    level = [logging.WARNING, logging.INFO, logging.DEBUG][min(args.verbose, 2)]
    logging.basicConfig(level=level, format="%(levelname)s %(name)s: %(message)s")
    # numerical warnings (overflow in a solve that then fails the finiteness check) would add
    # lines to the one-line error; they are shown with -v
    logging.captureWarnings(True)
    logging.getLogger("py.warnings").setLevel(logging.WARNING if args.verbose else logging.ERROR)
    if not hasattr(args, "func"):
        parser.print_help()
        return 2
    try:
        return int(args.func(args) or 0)
    except InputError as exc:
        flags = {**COMMON_FIELD_FLAGS, **getattr(args, "field_flags", {})}
        print(f"inwheel: error: {field_as_flag(exc, flags)}", file=sys.stderr)
        return 2
    except MissingDependencyError as exc:
        print(f"inwheel: error: {exc}", file=sys.stderr)
        return 2
    except FileNotFoundError as exc:
        print(f"inwheel: error: file not found: {exc.filename}", file=sys.stderr)
        return 2
    except InwheelError as exc:
        print(f"inwheel: error: {exc}", file=sys.stderr)
        return 1
    except KeyboardInterrupt:
        print("inwheel: interrupted", file=sys.stderr)
        return 130
    except OSError as exc:  # the last resort: readers and writers say this in their own words
        where = f"{exc.filename}: " if exc.filename else ""
        print(f"inwheel: error: {where}{exc.strerror or exc}", file=sys.stderr)
        user = (PermissionError, IsADirectoryError, NotADirectoryError, FileExistsError)
        return 2 if isinstance(exc, user) else 1
    except Exception as exc:
        if args.verbose >= 2:
            raise
        text = " ".join(str(exc).split()) or "(no message)"
        print(f"inwheel: internal error: {type(exc).__name__}: {text[:300]} (a bug; run with "
              "-vv for the traceback)", file=sys.stderr)
        return 1


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
