"""The arguments every command that takes one scenario shares: a file or ``--preset``, ``--set``, ``--out``.

Argument parsing only: :func:`scenario_source` says which scenario the arguments name and with
which overrides; the command loads it (``load_scenario(*scenario_source(args))``).
"""

from __future__ import annotations

import argparse
from collections.abc import Callable, Iterable, Iterator, Sequence
from typing import TYPE_CHECKING

from scarapid.errors import ParameterError

if TYPE_CHECKING:
    from scarapid._typing import JSONDict


def overrides(assignments: Sequence[str] | None) -> JSONDict:
    """``--set SECTION.KEY=VALUE`` assignments as ``{"section.key": value}`` (TOML values).

    An empty value (``--set reference.t_b_s=``) removes the key, so that its default or another key
    (``speed_m_s``) applies.

    Parameters
    ----------
    assignments : list of str, optional
        The assignments as given on the command line.
    """
    from scarapid import config  # loads NumPy (through the type aliases): not to build the parser (start-up time)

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


class LazyChoices:
    """An option's choices, looked up when a value is checked or the help is shown (see :func:`lazy_choices`)."""

    def __init__(self, load: Callable[[], Iterable[str]]) -> None:
        self._load = load
        self._names: tuple[str, ...] | None = None

    def _get(self) -> tuple[str, ...]:
        if self._names is None:
            self._names = tuple(self._load())
        return self._names

    def __iter__(self) -> Iterator[str]:
        return iter(self._get())

    def __contains__(self, value: object) -> bool:
        return value in self._get()

    def __len__(self) -> int:
        return len(self._get())

    def __repr__(self) -> str:
        return repr(self._get())


def lazy_choices(action: argparse.Action, load: Callable[[], Iterable[str]]) -> argparse.Action:
    """Give ``action`` the choices ``load()`` returns, called when a value is checked or the help is shown.

    For choices that a module of a lower floor defines, which building the parser of every command
    should not import (start-up time). ``add_argument`` reads its choices at once, so the action is
    added without them and gets them here.

    Parameters
    ----------
    action : argparse.Action
        The option, as ``add_argument`` returned it (without ``choices``).
    load : callable
        Returns the choices, in the order the help lists them.
    """
    action.choices = LazyChoices(load)
    return action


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
