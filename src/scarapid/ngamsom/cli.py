"""``scarapid ngamsom bounds | grid | design | certify | simulate | compare``: argument parsing only.

Each command checks its flags and calls :mod:`scarapid.ngamsom.study`, which
computes everything before anything is written to ``--out``. The study (and
the bounds, for ``--mp-max``) load ``scipy.optimize``, which building the
parser of every ``scarapid`` command does not need: they are imported when a
command of this group runs.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, cast

import numpy as np

from scarapid import _validate as V
from scarapid._cliargs import lazy_choices
from scarapid.errors import ParameterError
from scarapid.ngamsom import paper

if TYPE_CHECKING:
    import argparse

    from scarapid._io import CommandResult
    from scarapid._typing import FloatArray


def _data_choices() -> tuple[str, ...]:
    from scarapid.ngamsom.design import DATA  # loads SciPy: read when a value is checked (start-up time)

    return DATA


def _sign_choices() -> tuple[str, ...]:
    from scarapid.ngamsom.design import SIGNS  # loads SciPy: read when a value is checked (start-up time)

    return SIGNS


def _phases() -> tuple[str, ...]:
    from scarapid.ngamsom.simulate import PHASES  # loads the compiled core: only when a phase is read (start-up time)

    return tuple(PHASES)


def _common(p: argparse.ArgumentParser) -> None:
    data = p.add_argument(
        "--data",
        default="paper",
        help="uncertain model: paper (the printed A*, B* and Tables 1-2) or derived (our bounds)",
    )
    lazy_choices(data, _data_choices)
    sign = p.add_argument(
        "--sign",
        default="correct",
        help="sign of E_j for the Delta B elements: correct (E_j = -e_i K_k) or paper (+e_i K_k)",
    )
    lazy_choices(sign, _sign_choices)
    p.add_argument(
        "--mp-max",
        type=float,
        default=None,
        metavar="KG",
        help="largest payload m_p,max, kg (default: the stated 0.6 m2 = 2.07 kg)",
    )
    p.add_argument(
        "--out", default=None, help="directory for JSON and figures, written all or nothing (default: print only)"
    )


def _mp_max(args: argparse.Namespace) -> float:
    from scarapid.ngamsom.bounds import check_mp_max, default_mp_max  # loads scipy.optimize: see the docstring

    return default_mp_max() if args.mp_max is None else check_mp_max(args.mp_max)


def _check(args: argparse.Namespace) -> float:
    from scarapid.ngamsom.design import DATA, SIGNS  # loads SciPy: see the docstring

    if args.data not in DATA:
        raise ParameterError(f"--data must be one of {DATA}, got {args.data!r}")
    if args.sign not in SIGNS:
        raise ParameterError(f"--sign must be one of {SIGNS}, got {args.sign!r}")
    return _mp_max(args)


def _tolerance(args: argparse.Namespace) -> float | None:
    if getattr(args, "tolerance", None) is None:
        return None
    return V.scalar(args.tolerance, "--tolerance", positive=True)


def _box(args: argparse.Namespace) -> str:
    """--box, checked against --data."""
    which = getattr(args, "box", "inner")
    if which not in ("inner", "outer"):
        raise ParameterError(f"--box must be 'inner' or 'outer', got {which!r}")
    if which == "outer" and args.data != "derived":
        raise ParameterError("--box outer needs --data derived (the printed box has no guaranteed bounds)")
    return cast(str, which)


def _axis(lo: object, hi: object, n: object, name: str) -> FloatArray:
    n = int(V.scalar(n, f"--n-{name}", positive=True))
    lo, hi = V.scalar(lo, f"--{name}-min"), V.scalar(hi, f"--{name}-max")
    if not hi >= lo:
        raise ParameterError(f"--{name}-max ({hi:g}) must be >= --{name}-min ({lo:g})")
    return np.linspace(lo, hi, n) if n > 1 else np.array([lo])


def _gain(args: argparse.Namespace) -> str:
    if args.gain not in ("printed", "design"):
        raise ParameterError(f"--gain must be 'printed' or 'design', got {args.gain!r}")
    return cast(str, args.gain)


#: default decay-rate tolerance of the continuum certificate, 1/s
RATE_TOL = 1e-3


def _continuum_args(args: argparse.Namespace, mp: float) -> float:
    _gain(args)
    if not mp > 0:
        raise ParameterError("--continuum needs --mp-max > 0 kg")
    return V.scalar(RATE_TOL if args.rate_tol is None else args.rate_tol, "--rate-tol", positive=True)


def _case(args: argparse.Namespace) -> int:
    from scarapid.ngamsom.simulate import CASES  # loads the compiled core: not to build the parser (start-up time)

    try:
        case = int(args.case)
    except ValueError:
        raise ParameterError(f"--case must be 1 or 2, got {args.case!r}") from None
    if case not in CASES:
        raise ParameterError(f"--case must be 1 or 2, got {args.case!r}")
    return case


def _bounds(args: argparse.Namespace) -> CommandResult:
    from scarapid.ngamsom import study  # loads scipy.optimize: see the docstring

    mp = _check(args)
    return study.bounds_cmd(mp, rigorous=args.rigorous, tolerance=_tolerance(args))


def _grid(args: argparse.Namespace) -> CommandResult:
    from scarapid.ngamsom import study  # loads scipy.optimize: see the docstring

    mp = _check(args)
    n_rho, n_eta = V.count(args.n_rho, "--n-rho"), V.count(args.n_eta, "--n-eta")
    items = V.zgrid_footprint(n_rho, n_eta, figure=args.out is not None)
    what = f"--n-rho {n_rho} x --n-eta {n_eta} = {n_rho * n_eta} grid points"
    V.check_footprint(items, dict.fromkeys(items, what), "use fewer --n-rho or --n-eta values")
    rho = _axis(args.rho_min, args.rho_max, args.n_rho, "rho")
    eta = _axis(args.eta_min, args.eta_max, args.n_eta, "eta")
    return study.grid_cmd(rho, eta, data=args.data, sign=args.sign, mp_max=mp, box=_box(args), progress=args.progress)


def _design(args: argparse.Namespace) -> CommandResult:
    from scarapid.ngamsom import study  # loads scipy.optimize: see the docstring

    mp = _check(args)
    return study.design_cmd(args.rho, args.eta, data=args.data, sign=args.sign, mp_max=mp, box=_box(args))


def _certify(args: argparse.Namespace) -> CommandResult:
    from scarapid.ngamsom import study  # loads scipy.optimize: see the docstring

    mp = _check(args)
    if not args.continuum and args.rate_tol is not None:
        raise ParameterError("--rate-tol is the continuum certificate's tolerance: it needs --continuum")
    rate_tol = _continuum_args(args, mp) if args.continuum else RATE_TOL  # checked before any computation
    return study.certify_cmd(
        args.rho,
        args.eta,
        data=args.data,
        sign=args.sign,
        mp_max=mp,
        box=_box(args),
        lmi=not args.no_lmi,
        continuum=args.continuum,
        continuum_gain=args.gain,
        rate_tol=rate_tol,
    )


#: word forms of the phase strings (a value starting with "-" is awkward on a command line)
PHASE_WORDS = {"pp": "++", "pm": "+-", "mp": "-+", "mm": "--"}


def normalize_argv(argv: list[str]) -> list[str]:
    """Join ``--phase -+`` into ``--phase=-+``: argparse reads a separate "-+" or "--" as an option.

    Parameters
    ----------
    argv : list of str
        The command-line arguments.
    """
    if "--phase" not in argv:
        return argv
    phases = _phases()
    out, i = [], 0
    while i < len(argv):
        if argv[i] == "--phase" and i + 1 < len(argv) and argv[i + 1] in phases:
            out.append(f"--phase={argv[i + 1]}")
            i += 2
        else:
            out.append(argv[i])
            i += 1
    return out


def _phase(value: str | list[str]) -> str:
    if isinstance(value, list) and not value:  # argparse turns "--phase=--" into []
        return "--"
    phase = cast(str, value)  # otherwise the string given
    return PHASE_WORDS.get(phase, phase)


def _simulate(args: argparse.Namespace) -> CommandResult:
    from scarapid.ngamsom import study  # loads scipy.optimize: see the docstring
    from scarapid.ngamsom.simulate import check_phase

    mp = _check(args)
    case = _case(args)
    phase = _phase(args.phase)
    check_phase(phase)
    return study.simulate_cmd(
        case,
        phase,
        gain=_gain(args),
        rho=args.rho,
        eta=args.eta,
        data=args.data,
        sign=args.sign,
        mp_max=mp,
        method=args.method,
    )


def _compare(args: argparse.Namespace) -> CommandResult:
    from scarapid.ngamsom import study  # loads scipy.optimize: see the docstring

    mp = _check(args)
    case = _case(args)
    return study.compare_cmd(
        case, gain=_gain(args), rho=args.rho, eta=args.eta, data=args.data, sign=args.sign, mp_max=mp
    )


def _box_arg(p: argparse.ArgumentParser) -> None:
    p.add_argument(
        "--box",
        default="inner",
        choices=("inner", "outer"),
        help="uncertainty box: inner (sampled) or outer (guaranteed; needs --data derived)",
    )


def register(subparsers: argparse._SubParsersAction[argparse.ArgumentParser], common: argparse.ArgumentParser) -> None:
    """Add the ``ngamsom`` command group.

    Parameters
    ----------
    subparsers : argparse._SubParsersAction
        The command line's subcommands, to add the group to.
    common : argparse.ArgumentParser
        Parent parser with the options every command takes (--json, --debug, --quiet).
    """
    desc = (
        'P. Ngamsom, "A Graphical Robust PID Controller Design for Time-Varying Uncertain Systems with '
        'Applications to Trajectory Tracking of a Load-Varying Rigid SCARA": bounds, the Riccati design and '
        "Theorem 1, the max eig Z surface, certificates, simulations and the comparison"
    )
    g = subparsers.add_parser(
        "ngamsom", help="Ngamsom's graphical robust PID for a load-varying SCARA", description=desc
    )
    sub = g.add_subparsers(dest="ngamsom_command", required=True, metavar="COMMAND")

    def command(name: str, hlp: str) -> argparse.ArgumentParser:
        return sub.add_parser(name, parents=[common], help=hlp, description=f"{hlp} (Ngamsom)")

    def design_point(p: argparse.ArgumentParser) -> None:
        p.add_argument(
            "--rho",
            type=float,
            default=paper.RHO_STAR,
            help="design weight rho > 0 of the Riccati equation -2I = PA + A'P - 2 rho P B B' P (the paper's choice)",
        )
        p.add_argument(
            "--eta",
            type=float,
            default=paper.ETA_STAR,
            help="gain multiplier eta >= 1, K = eta rho B' P (the paper's choice)",
        )

    p = command("bounds", "nominal values and bounds of the ten time-varying elements (Eq. 4, Tables 1-2)")
    _common(p)
    p.add_argument("--rigorous", action="store_true", help="add guaranteed (outer) bounds by interval bisection")
    p.add_argument(
        "--tolerance", type=float, default=None, help="outer minus attained extremum, table units (default 1e-3)"
    )
    p.set_defaults(func=_bounds)

    p = command("grid", "max eig Z(rho, eta) of Theorem 1 over a (rho, eta) grid, compiled (Fig. 2)")
    _common(p)
    p.add_argument("--rho-min", type=float, default=0.1, help="smallest rho")
    p.add_argument("--rho-max", type=float, default=10.0, help="largest rho")
    p.add_argument("--n-rho", type=int, default=100, help="number of rho values")
    p.add_argument("--eta-min", type=float, default=1.0, help="smallest eta")
    p.add_argument("--eta-max", type=float, default=200.0, help="largest eta")
    p.add_argument("--n-eta", type=int, default=100, help="number of eta values")
    p.add_argument("--progress", action="store_true", help="show the progress bar even when stderr is not a terminal")
    _box_arg(p)
    p.set_defaults(func=_grid)

    for name, func, hlp in (
        ("design", _design, "P, K and max eig Z of Theorem 1 at one (rho, eta)"),
        ("certify", _certify, "vertex test, frozen corners, LMI and Floquet multipliers at one (rho, eta)"),
    ):
        p = command(name, hlp)
        _common(p)
        design_point(p)
        _box_arg(p)
        if name == "certify":
            p.add_argument(
                "--no-lmi",
                action="store_true",
                help="skip the LMI certificate (skipped with a note anyway when the lmi extra, "
                "cvxpy and clarabel, is not installed)",
            )
            p.add_argument(
                "--continuum", action="store_true", help="certificate for every t and m_p, verified rigorously"
            )
            p.add_argument(
                "--gain",
                default="design",
                choices=("design", "printed"),
                help="K of the continuum certificate: the designed or the printed one",
            )
            p.add_argument("--rate-tol", type=float, default=None,
                           help=f"continuum: decay-rate tolerance, 1/s (needs --continuum; default {RATE_TOL:g})")
        p.set_defaults(func=func)

    for name, func, hlp in (
        ("simulate", _simulate, "nonlinear closed-loop simulation of case 1 or 2 (Section 4), compiled"),
        ("compare", _compare, "PID vs sliding mode vs computed torque on case 1 or 2, all four disturbance phases"),
    ):
        p = command(name, hlp)
        _common(p)
        p.add_argument(
            "--case", default="1", choices=("1", "2"), help="1: q(0) = (1.5, -1.5) rad; 2: e(0) = (0.05, 0.05) rad"
        )
        if name == "simulate":
            phase = p.add_argument(
                "--phase",
                default="++",
                help="starting signs of the square-wave disturbances T_d1, T_d2 (the paper does not "
                "say): ++, +-, -+, -- or pp, pm, mp, mm",
            )
            lazy_choices(phase, lambda: (*_phases(), *PHASE_WORDS))
            p.add_argument(
                "--method",
                default="dopri5",
                choices=("dopri5", "rk4"),
                help="integration method (rk4 steps align with the disturbance switches)",
            )
        p.add_argument(
            "--gain",
            default="printed",
            choices=("printed", "design"),
            help="printed (the paper's K) or design (our design at --rho, --eta)",
        )
        design_point(p)
        p.set_defaults(func=func)
