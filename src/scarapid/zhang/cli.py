"""``scarapid zhang design | simulate | load-study | tune``: argument parsing only.

Each command offers only the options it uses; every option maps onto a key of
the configuration (``--set SECTION.KEY=VALUE`` reaches all of them).
"""

from __future__ import annotations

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


def _overrides(args) -> dict:
    from scarapid.zhang.config import deep_update, parse_assignment

    o: dict = {}
    for text in args.set or []:
        deep_update(o, parse_assignment(text))
    for name in OPTIONS[args.zhang_command]:
        value = getattr(args, name, None)
        if value is not None:
            section, key = TARGETS[name]
            deep_update(o, {section: {key: list(value) if isinstance(value, list) else value}})
    return o


def _runner(which):
    def run(args):
        from scarapid.zhang import config, study

        cfg = config.load(args.config, _overrides(args))
        return {
            "design": study.design,
            "simulate": study.simulate_cmd,
            "load-study": study.load_study_cmd,
            "tune": study.tune_cmd,
        }[which](cfg)

    return run


def _add_option(p, name: str) -> None:
    spec = {
        "start": dict(nargs=2, type=float, metavar=("X", "Y"), help="path start, m"),
        "end": dict(nargs=2, type=float, metavar=("X", "Y"), help="path end, m"),
        "t_f": dict(flag="--t-f", type=float, help="move time, s"),
        "t_b": dict(flag="--t-b", type=float, help="blend time, s"),
        "v": dict(type=float, help="cruise speed along the path, m/s (instead of --t-b)"),
        "branch": dict(type=int, choices=(1, -1), help="elbow branch +1 or -1"),
        "method": dict(choices=("ab4", "rk4", "dopri5"), help="integration method"),
        "dt": dict(type=float, help="fixed step, s"),
        "formulation": dict(choices=("I", "II"), help="I (beta, beta_dot, z) or II (Eq. 36)"),
        "convention": dict(choices=("physical", "paper"), help="model convention"),
        "m3": dict(type=float, help="tip mass, kg"),
        "N": dict(type=int, help="evaluation points of J"),
        "threads": dict(type=int, help="threads for batch simulations"),
    }[name]
    flag = spec.pop("flag", f"--{name}")
    p.add_argument(flag, dest=name, **spec)


def register(subparsers, common) -> None:
    """Add ``zhang`` with its four commands."""
    z = subparsers.add_parser("zhang", help="Zhang's model-based PID for the Adept 550 (Zhang 2010)")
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
        for opt in OPTIONS[name]:
            _add_option(p, opt)
        p.set_defaults(func=_runner(name))
