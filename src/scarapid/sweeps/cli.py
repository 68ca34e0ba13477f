"""``scarapid sweep SPEC.toml --out RESULTS`` and ``scarapid sweep summarize RESULTS``: argument parsing only."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from scarapid import config
from scarapid._io import CommandResult, check_out_dir, figure_writer, json_writer, write_outputs
from scarapid.sweeps import store
from scarapid.sweeps.runner import CONNECT_TIMEOUT_S, WORKER_MEMORY_MIB, Interrupted, run
from scarapid.sweeps.spec import Spec, read_spec
from scarapid.sweeps.summary import AGGREGATES, default_out, summarize

COMMANDS = ("run", "summarize")


def normalize_argv(argv: list[str]) -> list[str]:
    """``sweep SPEC.toml ...`` is ``sweep run SPEC.toml ...`` (the spec is the common case).

    Parameters
    ----------
    argv : list of str
        The command line's arguments (without the program name).
    """
    i = next((i for i, a in enumerate(argv) if not a.startswith("-")), None)
    if i is None or argv[i] != "sweep" or i + 1 >= len(argv):
        return argv
    nxt = argv[i + 1]
    if nxt in COMMANDS or nxt in ("-h", "--help"):
        return argv
    return [*argv[: i + 1], "run", *argv[i + 1 :]]


def _run(args: argparse.Namespace) -> CommandResult:
    spec = read_spec(args.spec)
    try:
        res = run(spec, args.out, workers=args.workers, scheduler=args.scheduler, timeout_s=args.timeout,
                  n_threads=args.threads, force=args.force)
    except Interrupted as exc:
        print(f"scarapid: {exc}", file=sys.stderr)
        raise SystemExit(130) from None
    text = (f"sweep {args.spec}: {res['n_runs']} runs in {res['n_chunks']} chunks of <= {spec.chunk_size} runs; "
            f"{res['computed']} computed, {res['skipped']} already in {res['out']}"
            + (f", {len(res['recomputed'])} damaged and recomputed" if res["recomputed"] else "")
            + f"; {res['failed_runs_total']} failed runs in the dataset"
            + (f" ({res['failed_runs']} of them computed now)" if res["computed"] and res["skipped"] else "")
            + f"; {res['elapsed_s']:.3g} s in all")
    if res["computed"]:
        text += f", {res['runs_per_s']:.4g} runs/s while computing"
    text += f"\nsummary: scarapid sweep summarize {res['out']}"
    data = {k: v for k, v in res.items() if k not in ("chunk_compute_s", "chunk_write_s")}
    note = redesign_note(spec)
    return CommandResult(data, text, notes=[note] if note else [])


def redesign_note(spec: Spec) -> str | None:
    """What a user must know when the base scenario designs its gains and the axes change the design model.

    A designed controller (``[controller] design``) is designed again for every run from the run's own
    arm and payload, so a payload or arm sweep moves the gains with it unless they are held.

    Parameters
    ----------
    spec : Spec
        The sweep.
    """
    c = spec.base.controller
    design = getattr(c, "design", None)
    held_by_key = design in ("pole_placement", "loop_shaping")  # (the designs that read design_payload_kg)
    payload_held = held_by_key and getattr(c, "design_payload_kg", None) is not None
    keys = [k for a in spec.axes for k in ((a.key,) if a.key else a.keys or ())]
    moved = [k for k in keys if k.startswith("arm.") or (k.startswith("payload.") and not payload_held)]
    if design is None or not moved:
        return None
    can_hold_payload = held_by_key and hasattr(c, "design_payload_kg")
    hold = ("set [controller] design_payload_kg to design once, for one payload"
            if can_hold_payload and any(k.startswith("payload.") for k in moved) else "give the gains to hold them")
    return (f"the gains are designed again for every run ([controller] design = {design!r}), so they change "
            f"with {', '.join(moved)}; {hold}")


def _summarize(args: argparse.Namespace) -> CommandResult:
    fix = dict(config.parse_assignment(a) for a in args.fix or [])
    with store.lock(Path(args.results), shared=True):  # until the summary is written: no sweep starts meanwhile
        out = check_out_dir(args.summary_out if args.summary_out is not None else default_out(args.results))
        s = summarize(args.results, by=args.by, top=args.top, axes=tuple(args.heatmap) if args.heatmap else None,
                      value=args.value, agg=args.agg, fix=fix, bins=args.bins, log=args.log)
        files = {"summary.json": json_writer(s["data"]), **{n: figure_writer(d) for n, d in s["figures"].items()}}
        written = write_outputs(out, files)
    return CommandResult(s["data"], s["text"] + "".join(f"\nwrote {p}" for p in written))


def register(subparsers: argparse._SubParsersAction[argparse.ArgumentParser],
             common: argparse.ArgumentParser) -> None:
    """Add ``sweep`` with its commands ``run`` (the default) and ``summarize``.

    Parameters
    ----------
    subparsers : argparse._SubParsersAction
        The command line's subcommands, to add the group to.
    common : argparse.ArgumentParser
        Parent parser with the options every command takes (--json, --debug, --quiet).
    """
    s = subparsers.add_parser("sweep", help="sweeps and Monte Carlo over scenario keys on Dask, results in Parquet",
                              description="scarapid sweep SPEC.toml --out RESULTS runs a sweep (resumable); "
                              "scarapid sweep summarize RESULTS reports on it")
    ss = s.add_subparsers(dest="sweep_command", required=True)
    p = ss.add_parser("run", parents=[common], help="run a sweep spec (the default: `scarapid sweep SPEC.toml`)")
    p.add_argument("spec", help="sweep spec (.toml)")
    p.add_argument("--out", required=True, help="results directory (an existing one of the same sweep is resumed)")
    p.add_argument("--workers", type=int, help="worker processes of the local Dask cluster (default and maximum: "
                   f"one per core and per {WORKER_MEMORY_MIB} MiB of available memory)")
    p.add_argument("--scheduler", help="address of an existing Dask scheduler, e.g. tcp://host:8786 "
                   "(default: a local cluster, see --workers)")
    p.add_argument("--timeout", type=float, default=CONNECT_TIMEOUT_S,
                   help=f"seconds to wait for --scheduler (default {CONNECT_TIMEOUT_S:g})")
    p.add_argument("--threads", type=int, help="threads of each chunk's compiled batch (default: cores / workers)")
    p.add_argument("--force", action="store_true", help="discard the results (chunks, summary, manifest) of another "
                   "sweep in --out")
    p.set_defaults(func=_run)
    p = ss.add_parser("summarize", parents=[common], help="feasible fraction, best runs, heat map, feasibility region")
    p.add_argument("results", help="a sweep's results directory")
    p.add_argument("--out", dest="summary_out", help="directory for the figures and summary.json "
                   "(default: RESULTS/_summary)")
    p.add_argument("--by", help="metric ranking the runs, smallest first (default: J_mm2, e_tf_mm or t_enter_band_s)")
    p.add_argument("--top", type=int, default=5, help="how many best runs to list (default 5)")
    p.add_argument("--heatmap", nargs=2, metavar=("X", "Y"), help="two coordinates of the heat map "
                   "(default: the first two coordinates that vary)")
    p.add_argument("--value", help="metric or controller parameter (controller.KP1) of the heat map (default: --by)")
    p.add_argument("--agg", choices=AGGREGATES, default="mean", help="how runs in one cell combine (default mean)")
    p.add_argument("--fix", action="append", metavar="KEY=VALUE",
                   help="keep only runs with this coordinate value, repeatable (default: every run)")
    p.add_argument("--bins", type=int, help="bins per heat-map axis with more distinct values (default: about the "
                   "square root of their number, at most 20)")
    p.add_argument("--log", action="store_true",
                   help="heat map of --value on a logarithmic scale, for metrics that span decades (default: linear)")
    p.set_defaults(func=_summarize)
