"""The ``lga`` command line: one sub-command per experiment driver.

Each driver module exposes ``add_parser(subparsers)`` which registers its sub-command and sets
``func`` to a callable taking the parsed arguments and returning an exit code. The drivers are thin:
they build a config, call the experiment function (the same one the tests call) and write results.
"""

from __future__ import annotations

import argparse
import sys
from collections.abc import Sequence


def build_parser() -> argparse.ArgumentParser:
    from . import __version__

    parser = argparse.ArgumentParser(prog="lga", description="Latent Goal Analysis (Rolf & Asada) experiments.")
    parser.add_argument("--version", action="version", version=f"lga_cpp {__version__}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND")
    for module in _driver_modules():
        module.add_parser(sub)
    return parser


def _driver_modules() -> list:
    """The driver modules whose sub-commands ``lga`` offers: every module of
    ``lga_cpp.experiments`` that defines ``add_parser``, ordered by its ``CLI_ORDER`` (default 50)
    then name. A new driver therefore registers itself by existing; no shared list to edit."""
    import importlib
    import pkgutil

    from . import experiments

    modules = []
    for info in pkgutil.iter_modules(experiments.__path__):
        module = importlib.import_module(f"{experiments.__name__}.{info.name}")
        if hasattr(module, "add_parser"):
            modules.append(module)
    return sorted(modules, key=lambda m: (getattr(m, "CLI_ORDER", 50), m.__name__))


def main(argv: Sequence[str] | None = None) -> int:
    """Run ``lga ...``. Bad input (a ValueError, e.g. a parameter out of range or a malformed line of
    a data file, or a missing/unreadable file) is reported as ``lga COMMAND: error: MESSAGE`` with
    exit status 2, like argparse's own errors, instead of a traceback; ``LGA_TRACEBACK=1`` in the
    environment re-raises it with the traceback. Other exceptions (bugs) keep their traceback."""
    import os

    parser = build_parser()
    args = parser.parse_args(argv)
    if not getattr(args, "func", None):
        parser.print_help(sys.stderr)
        return 2
    try:
        return int(args.func(args) or 0)
    except (ValueError, OSError) as exc:
        if os.environ.get("LGA_TRACEBACK"):
            raise
        where = f"{exc.filename}: " if isinstance(exc, OSError) and exc.filename else ""
        msg = exc.strerror if isinstance(exc, OSError) and exc.strerror else str(exc)
        print(f"lga {args.command}: error: {where}{msg}", file=sys.stderr)
        return 2
