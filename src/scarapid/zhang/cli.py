"""``scarapid zhang design | simulate | load-study | tune``: argument parsing only."""

from __future__ import annotations

from pathlib import Path

from scarapid.cli import Output
from scarapid.errors import ParameterError


def _overrides(args) -> dict:
    from scarapid.zhang.config import deep_update, parse_assignment

    o: dict = {}
    for text in args.set or []:
        deep_update(o, parse_assignment(text))
    tr = {}
    if args.start is not None:
        tr["start"] = list(args.start)
    if args.end is not None:
        tr["end"] = list(args.end)
    if args.t_f is not None:
        tr["t_f"] = args.t_f
    if args.t_b is not None:
        tr["t_b"] = args.t_b
    if args.v is not None:
        tr["v"] = args.v
    if args.branch is not None:
        tr["branch"] = args.branch
    if tr:
        deep_update(o, {"trajectory": tr})
    sim = {k: getattr(args, k) for k in ("method", "dt", "formulation") if getattr(args, k) is not None}
    if sim:
        deep_update(o, {"simulation": sim})
    arm = {}
    if args.convention is not None:
        arm["convention"] = args.convention
    if args.m3 is not None:
        arm["m3"] = args.m3
    if arm:
        deep_update(o, {"arm": arm})
    if args.N is not None:
        deep_update(o, {"evaluation": {"N": args.N}})
    if args.threads is not None:
        deep_update(o, {"tuner": {"n_threads": args.threads}})
    return o


def _prepare_out(out):
    if out is None:
        return None
    p = Path(out)
    if p.exists() and not p.is_dir():
        raise ParameterError(f"--out {p} exists and is not a directory")
    return p


def _runner(which):
    def run(args) -> Output:
        from scarapid.zhang import config, study

        out = _prepare_out(args.out)
        cfg = config.load(args.config, _overrides(args))
        res = {
            "design": study.design,
            "simulate": study.simulate_cmd,
            "load-study": study.load_study_cmd,
            "tune": study.tune_cmd,
        }[which](cfg)
        files = []
        if out is not None:  # only after everything succeeded
            out.mkdir(parents=True, exist_ok=True)
            files = [str(f) for f in res.write(out)]
        text = res.text + ("".join(f"\nwrote {f}" for f in files))
        return Output(res.data, text, files=files)

    return run


def register(subparsers, common) -> None:
    """Add ``zhang`` with its four commands."""
    z = subparsers.add_parser("zhang", help="Zhang's model-based PID for the Adept 550 (SPEC §4)")
    zs = z.add_subparsers(dest="zhang_command", required=True)
    helps = {
        "design": "Eq. 29 gains, back-out, transfer functions, step metrics, root locus",
        "simulate": "simulate the coupled closed loop and evaluate it against the requirement",
        "load-study": "critical tip mass from Routh, the coupled linearisation and nonlinear bisection",
        "tune": "search (p, zeta, omega_n) per joint for the largest requirement margin",
    }
    for name, hlp in helps.items():
        p = zs.add_parser(name, parents=[common], help=hlp, description=hlp)
        p.add_argument("--config", help="TOML file overriding the shipped preset")
        p.add_argument(
            "--set",
            action="append",
            metavar="SECTION.KEY=VALUE",
            help="override one config field (TOML value), e.g. --set pid.KP=[9,4]",
        )
        p.add_argument("--out", help="directory for figures and JSON (written only on success)")
        p.add_argument("--start", nargs=2, type=float, metavar=("X", "Y"), help="path start, m")
        p.add_argument("--end", nargs=2, type=float, metavar=("X", "Y"), help="path end, m")
        p.add_argument("--t-f", dest="t_f", type=float, help="move time, s")
        p.add_argument("--t-b", dest="t_b", type=float, help="blend time, s")
        p.add_argument("--v", type=float, help="cruise speed along the path, m/s (instead of --t-b)")
        p.add_argument("--branch", type=int, help="elbow branch +1 or -1")
        p.add_argument("--method", help="ab4, rk4 or dopri5")
        p.add_argument("--dt", type=float, help="fixed step, s")
        p.add_argument("--formulation", help="I (beta, beta_dot, z) or II (Eq. 36)")
        p.add_argument("--convention", help="physical or paper")
        p.add_argument("--m3", type=float, help="tip mass, kg")
        p.add_argument("--N", type=int, help="evaluation points of J")
        p.add_argument("--threads", type=int, help="threads for batch simulations")
        p.set_defaults(func=_runner(name))
