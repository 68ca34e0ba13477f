"""``scarapid bounds | design-map | certify FILE|--preset NAME``: argument parsing only.

Each command loads the scenario and calls :mod:`scarapid.robust.commands`, which computes
everything before anything is written to ``--out``. The computation loads ``scipy.optimize``,
which building the parser of every ``scarapid`` command does not need: it is imported when one
of these commands runs.
"""

from __future__ import annotations

import argparse
from typing import TYPE_CHECKING

from scarapid._cliargs import add_scenario_args, scenario_source
from scarapid.scenario.presets import describe

if TYPE_CHECKING:
    from scarapid._io import CommandResult

#: the commands and their one-line help (cli.GROUPS lists the same)
HELP = {
    "bounds": "element-wise bounds of a scenario's error linearisation over its operating set ([uncertainty])",
    "design-map": "max eig Z(rho, eta) of Theorem 1 on a scenario's sampled box: the certified region, the best K",
    "certify": "certificates of a scenario's loop over its operating set: Theorem 1, corners, LMI, Floquet",
}

#: default decay-rate tolerance of the continuum certificate, 1/s (as ``scarapid ngamsom certify``'s)
RATE_TOL = 1e-3


def _bounds(args: argparse.Namespace) -> CommandResult:
    from scarapid import _validate as V
    from scarapid.robust.commands import bounds_cmd  # loads scipy.optimize: see the docstring
    from scarapid.scenario import load_scenario

    tol = None if args.tolerance is None else V.scalar(args.tolerance, "--tolerance", positive=True)
    return bounds_cmd(load_scenario(*scenario_source(args)), rigorous=args.rigorous, tolerance=tol)


def _design_map(args: argparse.Namespace) -> CommandResult:
    from scarapid.robust.commands import design_map_cmd  # loads scipy.optimize: see the docstring
    from scarapid.scenario import load_scenario

    sc = load_scenario(*scenario_source(args))
    return design_map_cmd(sc, tuple(args.rho), tuple(args.eta), args.n, sign=args.sign)


def _certify(args: argparse.Namespace) -> CommandResult:
    from scarapid import _validate as V
    from scarapid.errors import ParameterError
    from scarapid.robust.certificate import certify_cmd  # loads scipy.optimize: see the docstring
    from scarapid.scenario import load_scenario

    if not args.continuum and args.rate_tol is not None:
        raise ParameterError("--rate-tol is the continuum certificate's tolerance: it needs --continuum")
    rate_tol = V.scalar(RATE_TOL if args.rate_tol is None else args.rate_tol, "--rate-tol", positive=True)
    sc = load_scenario(*scenario_source(args))
    return certify_cmd(sc, continuum=args.continuum, lmi=not args.no_lmi, rate_tol=rate_tol)


def register(subparsers: argparse._SubParsersAction[argparse.ArgumentParser], common: argparse.ArgumentParser) -> None:
    """Add ``bounds``, ``design-map`` and ``certify``.

    Parameters
    ----------
    subparsers : argparse._SubParsersAction
        The command line's subcommands, to add the commands to.
    common : argparse.ArgumentParser
        Parent parser with the options every command takes (--json, --debug, --quiet).
    """
    p = subparsers.add_parser("bounds", parents=[common], help=HELP["bounds"], description=HELP["bounds"])
    add_scenario_args(p, describe())
    p.add_argument("--rigorous", action="store_true",
                   help="add guaranteed (outer) bounds from the interval tape (generated for Ngamsom's arm "
                   "along r(t) = (sin t, cos t) only)")
    p.add_argument("--tolerance", type=float, default=None,
                   help="with --rigorous: outer minus attained extremum, the elements' units (default 1e-3)")
    p.set_defaults(func=_bounds)
    p = subparsers.add_parser("design-map", parents=[common], help=HELP["design-map"],
                              description=HELP["design-map"])
    add_scenario_args(p, describe())
    p.add_argument("--rho", type=float, nargs=2, default=[0.1, 10.0], metavar=("R0", "R1"),
                   help="range of the Riccati weight rho > 0 (-)")
    p.add_argument("--eta", type=float, nargs=2, default=[1.0, 200.0], metavar=("E0", "E1"),
                   help="range of the gain multiplier eta >= 1 (-)")
    p.add_argument("--n", type=int, default=100, help="values along each of rho and eta")
    p.add_argument("--sign", default="correct", choices=("correct", "paper"),
                   help="sign of E_j for the Delta B elements: correct (E_j = -e_i K_k) or paper (+e_i K_k)")
    p.set_defaults(func=_design_map)
    p = subparsers.add_parser("certify", parents=[common], help=HELP["certify"], description=HELP["certify"])
    add_scenario_args(p, describe())
    p.add_argument("--continuum", action="store_true",
                   help="add the certificate for every t and m_p, verified rigorously over the interval tape "
                   "(generated for Ngamsom's arm along r(t) = (sin t, cos t) only)")
    p.add_argument("--rate-tol", type=float, default=None,
                   help=f"continuum: decay-rate tolerance, 1/s (needs --continuum; default {RATE_TOL:g})")
    p.add_argument("--no-lmi", action="store_true",
                   help="skip the LMI certificate (skipped with a note anyway when the lmi extra, cvxpy and "
                   "clarabel, is not installed)")
    p.set_defaults(func=_certify)
