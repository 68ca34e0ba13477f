"""The arguments every command that takes one scenario shares: a file or ``--preset``, ``--set``, ``--out``.

Argument parsing only: :func:`scenario_source` says which scenario the arguments name and with
which overrides; the command loads it (``load_scenario(*scenario_source(args))``).
"""

from __future__ import annotations

import argparse
from collections.abc import Iterable, Sequence

from scarapid import config
from scarapid._typing import JSONDict
from scarapid.errors import ParameterError


def overrides(assignments: Sequence[str] | None) -> JSONDict:
    """``--set SECTION.KEY=VALUE`` assignments as ``{"section.key": value}`` (TOML values).

    An empty value (``--set reference.t_b_s=``) removes the key, so that its default or another key
    (``speed_m_s``) applies.

    Parameters
    ----------
    assignments : list of str, optional
        The assignments as given on the command line.
    """
    return dict(config.parse_assignment(a, allow_remove=True) for a in assignments or [])


def add_scenario_args(p: argparse.ArgumentParser, presets: Iterable[str]) -> None:
    """The arguments of a command that takes one scenario: a file or ``--preset``, ``--set``, ``--out``.

    Parameters
    ----------
    p : argparse.ArgumentParser
        The command's parser.
    presets : iterable of str
        The names ``--preset`` accepts (``scarapid.scenario.presets.describe()``).
    """
    p.add_argument("scenario", nargs="?", help="scenario file (.toml); give it or --preset")
    p.add_argument("--preset", choices=tuple(presets),
                   help="a shipped preset instead of a file (see `scarapid presets`; default: none)")
    p.add_argument("--set", action="append", metavar="SECTION.KEY=VALUE",
                   help="override one key (TOML value), e.g. --set payload.mass_kg=3.0; repeatable "
                   "(default: none)")
    p.add_argument("--out", default=None,
                   help="directory for the results (JSON) and figures, written all or nothing (default: print only)")


def scenario_source(args: argparse.Namespace) -> tuple[str, JSONDict]:
    """The scenario that :func:`add_scenario_args`' arguments name (a preset or a ``.toml`` path) and its overrides.

    Parameters
    ----------
    args : argparse.Namespace
        Parsed arguments of a command built with :func:`add_scenario_args`.

    Returns
    -------
    source : str
        The preset's name or the file's path, for ``load_scenario``.
    overrides : dict
        ``{"section.key": value}`` from ``--set``.
    """
    if (args.scenario is None) == (args.preset is None):
        raise ParameterError("give a scenario file or --preset NAME (see `scarapid presets`)")
    if args.scenario is not None and not str(args.scenario).endswith(".toml"):
        raise ParameterError(f"{args.scenario}: a scenario file ends in .toml (use --preset for a preset)")
    source = args.preset if args.preset is not None else args.scenario
    return str(source), overrides(args.set)
