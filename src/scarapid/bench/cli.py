"""``scarapid bench --quick``: argument parsing only (the measurements are in :mod:`scarapid.bench.quick`)."""

from __future__ import annotations

import argparse
from typing import TYPE_CHECKING

from scarapid.errors import ParameterError

if TYPE_CHECKING:
    from scarapid._io import CommandResult

HELP = "measure the README's headline ratios here, beside the README's figures (--quick: SciPy only, ~1 min)"


def _bench(args: argparse.Namespace) -> CommandResult:
    if not args.quick:
        raise ParameterError("bench needs --quick; the full benchmarks against Pinocchio, JAX, diffrax and "
                             "CVODES are `make bench` in the source tree")
    from scarapid._io import CommandResult  # these load NumPy and the compiled core: not at start-up
    from scarapid.bench.quick import run_quick, text

    result = run_quick(repeats=args.repeats, only=args.only)
    return CommandResult(result, text(result))


def register(subparsers: argparse._SubParsersAction[argparse.ArgumentParser],
             common: argparse.ArgumentParser) -> None:
    """Add ``bench``.

    Parameters
    ----------
    subparsers : argparse._SubParsersAction
        The command line's subcommands, to add the command to.
    common : argparse.ArgumentParser
        Parent parser with the options every command takes (--json, --debug, --quiet).
    """
    p = subparsers.add_parser("bench", parents=[common], help=HELP, description=HELP)
    p.add_argument("--quick", action="store_true",
                   help="the entries that need nothing beyond SciPy (the only mode of the installed command)")
    p.add_argument("--repeats", type=int, default=5,
                   help="interleaved pairs per entry (default 5; the slowest baselines take half as many)")
    p.add_argument("--only", nargs="*", default=None, metavar="ENTRY", help="entries to measure (default: all)")
    p.set_defaults(func=_bench)
