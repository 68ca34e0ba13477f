"""``scarapid zhang design | simulate | load-study | tune``: argument parsing only.

Each command offers only the options it uses; every option maps onto a key of
the configuration (``--set SECTION.KEY=VALUE`` reaches all of them).
"""

from __future__ import annotations

import argparse
from collections.abc import Callable
from typing import TYPE_CHECKING, Any, Protocol, cast

from scarapid._cliargs import lazy_choices

if TYPE_CHECKING:
    from scarapid._io import CommandResult
    from scarapid._typing import JSONDict

    class _LazyDefault(Protocol):
        """An argparse action whose default is computed when the help is shown (read by scarapid.cli)."""

        default_from: Callable[[], str]


#: the options of each command: those that shape the path, the integration, the arm, the evaluation, threads
_PATH = ("start", "end", "t_f", "t_b", "v", "branch")
OPTIONS = {
    "design": ("convention", "m3"),
    "simulate": (*_PATH, "method", "dt", "formulation", "convention", "m3", "N"),
    "load-study": (*_PATH, "dt", "convention", "m3", "N", "threads"),
    "tune": (*_PATH, "dt", "convention", "m3", "N", "threads"),
}
#: option -> (config section, key)
TARGETS = {
    "start": ("trajectory", "start"),
    "end": ("trajectory", "end"),
    "t_f": ("trajectory", "t_f"),
    "t_b": ("trajectory", "t_b"),
    "v": ("trajectory", "v"),
    "branch": ("trajectory", "branch"),
    "method": ("simulation", "method"),
    "dt": ("simulation", "dt"),
    "formulation": ("simulation", "formulation"),
    "convention": ("arm", "convention"),
    "m3": ("arm", "m3"),
    "N": ("evaluation", "N"),
    "threads": ("tuner", "n_threads"),
}


def _overrides(args: argparse.Namespace) -> JSONDict:
    from scarapid.zhang.config import deep_update, parse_assignment  # loads the scenario core: see _runner

    o: JSONDict = {}
    for text in args.set or []:
        deep_update(o, parse_assignment(text))
    for name in OPTIONS[args.zhang_command]:
        value = getattr(args, name, None)
        if value is not None:
            section, key = TARGETS[name]
            deep_update(o, {section: {key: list(value) if isinstance(value, list) else value}})
    return o


def _runner(which: str) -> Callable[[argparse.Namespace], CommandResult]:
    def run(args: argparse.Namespace) -> CommandResult:
        from scarapid.zhang import config, study  # SciPy, python-control, the compiled core: not at start-up

        cfg = config.load(args.config, _overrides(args))
        return {
            "design": study.design,
            "simulate": study.simulate_cmd,
            "load-study": study.load_study_cmd,
            "tune": study.tune_cmd,
        }[which](cfg)

    return run


def _preset_value(name: str) -> Callable[[], str]:
    """The text of the shipped preset's value of option ``name`` (read when the help is shown)."""

    def text() -> str:
        from scarapid.zhang import config  # the preset is a scenario's: loaded when the help is shown (start-up time)

        section, key = TARGETS[name]
        value = config.preset()[section].get(key)
        if value is None:
            return "not set"
        fmt: Callable[[object], str] = lambda v: f"{v:g}" if isinstance(v, float) else str(v)  # noqa: E731
        return " ".join(map(fmt, value)) if isinstance(value, list) else fmt(value)

    return text


def _methods() -> tuple[str, ...]:
    """The integration methods (``--method``), read when a value is checked or the help is shown."""
    from scarapid.simulate import METHODS  # loads the compiled extension: not to build the parser (start-up time)

    return tuple(METHODS)


def _add_option(p: argparse.ArgumentParser, name: str) -> None:
    specs: dict[str, dict[str, Any]] = {  # keyword arguments of add_argument
        "start": dict(nargs=2, type=float, metavar=("X", "Y"), help="path start (x, y), m"),
        "end": dict(nargs=2, type=float, metavar=("X", "Y"), help="path end (x, y), m"),
        "t_f": dict(flag="--t-f", type=float, metavar="S", help="move time t_f, s"),
        "t_b": dict(flag="--t-b", type=float, metavar="S", help="blend time t_b of Eq. 33-34, s (or --v)"),
        "v": dict(type=float, metavar="M_PER_S", help="cruise speed along the path, m/s (instead of --t-b)"),
        "branch": dict(type=int, choices=(1, -1), help="elbow branch of the inverse kinematics, +1 or -1"),
        "method": dict(help="integration method (the paper integrates with ab4)"),  # choices: _methods
        "dt": dict(type=float, metavar="S", help="step of the fixed-step methods, s"),
        "formulation": dict(choices=("I", "II"), help="I: states (beta, beta_dot, z); II: Eq. 36"),
        "convention": dict(choices=("physical", "paper"),
                           help="physical (I = mL^2/12, no gravity) or paper (Eq. 21-22: 7/12, in-plane gravity)"),
        "m3": dict(type=float, metavar="KG", help="tip mass m3, kg"),
        "N": dict(type=int, help="evaluation points N of J = (1/2N) sum e'e"),
        "threads": dict(type=int, help="threads of the batch simulations"),
    }
    spec = specs[name]
    flag = spec.pop("flag", f"--{name}")
    action = p.add_argument(flag, dest=name, **spec)
    if name == "method":
        lazy_choices(action, _methods)
    cast("_LazyDefault", action).default_from = _preset_value(name)


def register(subparsers: argparse._SubParsersAction[argparse.ArgumentParser], common: argparse.ArgumentParser) -> None:
    """Add ``zhang`` with its four commands.

    Parameters
    ----------
    subparsers : argparse._SubParsersAction
        The command line's subcommands, to add the group to.
    common : argparse.ArgumentParser
        Parent parser with the options every command takes (--json, --debug, --quiet).
    """
    desc = ("H. Zhang, \"PID Controller Design for a Nonlinear Motion Control Based on Modelling the Dynamics of "
            "Adept 550 Robot\" (2010): the Eq. 29 design, the coupled closed loop, the load study and a tuner. "
            "Defaults are the shipped preset's (scarapid/zhang/preset.toml and the zhang scenario preset).")
    z = subparsers.add_parser("zhang", help="Zhang's model-based PID for the Adept 550 (Zhang 2010)",
                              description=desc)
    zs = z.add_subparsers(dest="zhang_command", required=True, metavar="COMMAND")
    helps = {
        "design": "Eq. 29 gains, back-out, transfer functions, step metrics, root locus",
        "simulate": "simulate the coupled closed loop and evaluate it against the requirement",
        "load-study": "critical tip mass from Routh, the coupled linearisation and nonlinear bisection",
        "tune": "search (p, zeta, omega_n) per joint for the largest requirement margin",
    }
    for name, hlp in helps.items():
        p = zs.add_parser(name, parents=[common], help=hlp, description=f"{hlp} (Zhang 2010)")
        p.add_argument("--config", metavar="FILE",
                       help="TOML file overriding the shipped preset (default: the shipped preset.toml)")
        p.add_argument(
            "--set",
            action="append",
            metavar="SECTION.KEY=VALUE",
            help="override one config field (TOML value), e.g. --set pid.KP=[9,4]; repeatable (default: none)",
        )
        p.add_argument("--out", help="directory for figures and JSON, written all or nothing (default: print only)")
        for opt in OPTIONS[name]:
            _add_option(p, opt)
        p.set_defaults(func=_runner(name))
