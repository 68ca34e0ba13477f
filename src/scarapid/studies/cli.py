"""``scarapid study sampling SCENARIO.toml | --preset NAME``: argument parsing only."""

from __future__ import annotations

import argparse
from typing import TYPE_CHECKING, Any

from scarapid._cliargs import add_scenario_args, scenario_source
from scarapid.scenario.presets import names

if TYPE_CHECKING:
    from scarapid._io import CommandResult


def _gain(text: str) -> float | str:
    """``--back-calculation-gain``: a number of 1/s or ``tracking``."""
    if text == "tracking":
        return text
    try:
        return float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"a number of 1/s or 'tracking', got {text!r}") from None


def _sampling(args: argparse.Namespace) -> CommandResult:
    from scarapid._io import CommandResult, figure_writer, json_writer  # these load NumPy, the compiled core
    from scarapid.scenario import load_scenario  # and SciPy: not to build the parser (start-up time)
    from scarapid.studies.sampling import sampling_study

    sc = load_scenario(*scenario_source(args))
    kw: dict[str, Any] = {}  # keyword arguments of several types
    if args.sample_times_ms is not None:
        kw["sample_times_s"] = [1e-3 * v for v in args.sample_times_ms]
    if args.torque_fractions is not None:
        kw["torque_fractions"] = args.torque_fractions
    if args.delays is not None:
        kw["delays"] = args.delays
    if args.anti_windup is not None:
        kw["anti_windup"] = args.anti_windup
    if args.torque_sample_time_ms is not None:
        kw["torque_sample_time_s"] = 1e-3 * args.torque_sample_time_ms
    st = sampling_study(sc, back_calculation_gain=args.back_calculation_gain, refine=not args.no_refine,
                        n_threads=args.threads, **kw)
    name = sc.name or "scenario"
    text = f"{name}: {st.n_runs} compiled runs (dopri5, rtol 1e-9)\n" + st.markdown()
    files = {f"{name}_sampling.json": json_writer(st.to_dict()),
             f"{name}_sample_time.png": figure_writer(st.plot_sample_time),
             f"{name}_torque_limit.png": figure_writer(st.plot_torque_limit)}
    return CommandResult(st.to_dict(), text, files)


def register(subparsers: argparse._SubParsersAction[argparse.ArgumentParser],
             common: argparse.ArgumentParser) -> None:
    """Add ``study`` with its commands.

    Parameters
    ----------
    subparsers : argparse._SubParsersAction
        The command line's subcommands, to add the group to.
    common : argparse.ArgumentParser
        Parent parser with the options every command takes (--json, --debug, --quiet).
    """
    s = subparsers.add_parser("study", help="studies over a scenario (many compiled runs, tables and figures)")
    ss = s.add_subparsers(dest="study_command", required=True)
    hlp = ("sweep the sample time (with and without a one-sample delay) and the torque limit (per anti-windup "
           "scheme); where each requirement stops holding")
    p = ss.add_parser("sampling", parents=[common], help=hlp, description=hlp)
    add_scenario_args(p, names())
    p.add_argument("--sample-times-ms", type=float, nargs="+", metavar="MS",
                   help="sample times to sweep, ms, increasing (default: 0.25 to 16 ms in steps of sqrt 2, and 20)")
    p.add_argument("--delays", type=int, nargs="+", choices=(0, 1), help="computation delays, samples (default: 0 1)")
    p.add_argument("--torque-fractions", type=float, nargs="+", metavar="F",
                   help="torque limits as fractions of the unlimited loop's peak torque per joint, in (0, 1] "
                   "(default: 1 0.8 0.6 0.5 0.4 0.3 0.2)")
    p.add_argument("--anti-windup", nargs="+", choices=("none", "clamp", "back_calculation"),
                   help="anti-windup schemes of the torque-limit sweep (default: all three)")
    p.add_argument("--back-calculation-gain", type=_gain, metavar="PER_S",
                   help="back-calculation gain, 1/s, or 'tracking' for 1/sqrt(T_i T_d) of the slower joint, the "
                   "report's rule (default: the scenario's [actuator] back_calculation_gain)")
    p.add_argument("--torque-sample-time-ms", type=float, metavar="MS",
                   help="run the torque-limit sweep with a digital controller at this sample time, ms "
                   "(default: the scenario's controller; a continuous clamp chatters along the saturation)")
    p.add_argument("--no-refine", action="store_true", help="skip the bisection of each threshold")
    p.add_argument("--threads", type=int, help="threads of the compiled batches (default: all cores)")
    p.set_defaults(func=_sampling)
