"""``scarapid export SCENARIO.toml | --preset NAME --out DIR``: argument parsing only."""

from __future__ import annotations

import argparse
from typing import TYPE_CHECKING

from scarapid._cliargs import add_scenario_args, scenario_source
from scarapid.errors import ParameterError
from scarapid.scenario.presets import describe

if TYPE_CHECKING:
    from scarapid._io import CommandResult


def _export(args: argparse.Namespace) -> CommandResult:
    from scarapid._build import DIGEST  # these load the compiled core: not to build the parser (start-up time)
    from scarapid._io import CommandResult
    from scarapid.export.package import check_export_dir, export_controller
    from scarapid.scenario import load_scenario

    if args.out is None:
        raise ParameterError("export needs --out DIR, the directory of the C package")
    check_export_dir(args.out, args.force)  # before any computation
    sc = load_scenario(*scenario_source(args))
    pkg = export_controller(sc, name=args.name, precision="float" if args.float else "double",
                            measure=not args.no_measure)
    m = pkg.measured
    data = {"name": pkg.name, "family": pkg.family, "precision": pkg.precision, "params": pkg.params,
            "initial": pkg.initial, "samples": int(pkg.record.shape[0]), "files": sorted(pkg.files),
            "measured": m, "digest": DIGEST}
    lines = [f"{pkg.name}: the {pkg.precision} digital controller of {sc.name or 'the scenario'} ({pkg.family}), "
             f"{len(pkg.params)} parameters, a record of {pkg.record.shape[0]} samples"]
    if m is None:
        lines.append("not built here (no C compiler, or --no-measure): run `make -C DIR check`")
    else:
        rel = ", ".join(f"{r:.2g}" for r in m["max_rel_diff"])
        lines.append(f"built and checked here: torque difference {rel} of the peak; {pkg.name}_step "
                     f"{m['step_ns_median']:.0f} ns per call")
        if m["instructions_per_step"] is not None:
            lines[-1] += f", {m['instructions_per_step']:.0f} instructions"
    return CommandResult(data, "\n".join(lines), pkg.writers())


def register(subparsers: argparse._SubParsersAction[argparse.ArgumentParser],
             common: argparse.ArgumentParser) -> None:
    """Add ``export``.

    Parameters
    ----------
    subparsers : argparse._SubParsersAction
        The command line's subcommands, to add the command to.
    common : argparse.ArgumentParser
        Parent parser with the options every command takes (--json, --debug, --quiet).
    """
    hlp = "write a scenario's digital controller as a standalone C99 package (library, test, README)"
    p = subparsers.add_parser("export", parents=[common], help=hlp, description=hlp)
    add_scenario_args(p, describe())
    p.add_argument("--name", help="C prefix of the package's symbols (default: the scenario file's [export] "
                   "name, which a package's scenario.toml records, else the scenario's name)")
    p.add_argument("--float", action="store_true", help="single precision (default: double)")
    p.add_argument("--force", action="store_true", help="write into an existing non-empty --out directory")
    p.add_argument(
        "--no-measure",
        action="store_true",
        help="do not build, check and time the package here (it is built when a C compiler is found)",
    )
    p.set_defaults(func=_export)
