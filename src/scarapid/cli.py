"""The ``scarapid`` command line. Parses arguments and calls the public API; no numerics here.

Every command returns a :class:`~scarapid._io.CommandResult`, printed as JSON
(``--json``) or as text, whose files are written into ``--out`` all or
nothing, after every computation succeeded. A :class:`~scarapid.errors.ScarapidError`
becomes a one-line message and exit code 2 (a traceback only with ``--debug``);
``--out`` is checked before anything is computed.
"""

from __future__ import annotations

import argparse
import importlib
import json
import os
import sys
from collections.abc import Sequence
from typing import TYPE_CHECKING, Any, NoReturn

from scarapid import _progress
from scarapid._cliargs import add_scenario_args, scenario_source
from scarapid._optional import missing_dependency
from scarapid.errors import ScarapidError
from scarapid.scenario.presets import describe, names

if TYPE_CHECKING:
    from scarapid._io import CommandResult
    from scarapid._typing import JSONDict

DESCRIPTION = (
    "SCARA mechanics and PID design from compiled kernels. Reproduces H. Zhang, \"PID Controller Design for a "
    "Nonlinear Motion Control Based on Modelling the Dynamics of Adept 550 Robot\" (2010) and P. Ngamsom, "
    "\"A Graphical Robust PID Controller Design for Time-Varying Uncertain Systems with Applications to "
    "Trajectory Tracking of a Load-Varying Rigid SCARA\"."
)

#: modules that add a command group with ``register(subparsers, common)``, with the commands each adds
#: and their one-line help: ``scarapid --help`` lists them from here, and a group's module is imported
#: only when one of its commands runs (start-up time); tests/test_cli_start.py checks that the helps agree
GROUPS: dict[str, dict[str, str]] = {
    "scarapid.zhang.cli": {"zhang": "Zhang's model-based PID for the Adept 550 (Zhang 2010)"},
    "scarapid.ngamsom.cli": {"ngamsom": "Ngamsom's graphical robust PID for a load-varying SCARA"},
    "scarapid.studies.cli": {"study": "studies over a scenario (many compiled runs, tables and figures)"},
    "scarapid.sweeps.cli": {"sweep": "sweeps and Monte Carlo over scenario keys on Dask, results in Parquet"},
    "scarapid.arms.cli": {
        "arm": "an arm as data: a TOML [arm] table or a URDF file, summarised, written as URDF or checked"
    },
    "scarapid.export.cli": {
        "export": "write a scenario's digital controller as a standalone C99 package (library, test, README)"
    },
    "scarapid.robust.cli": {
        "bounds": "element-wise bounds of a scenario's error linearisation over its operating set ([uncertainty])",
        "design-map": "max eig Z(rho, eta) of Theorem 1 on a scenario's sampled box: the certified region, the best K",
        "certify": "certificates of a scenario's loop over its operating set: Theorem 1, corners, LMI, Floquet",
    },
    "scarapid.bench.cli": {
        "bench": "measure the README's headline ratios here, beside the README's figures (--quick: SciPy only, ~1 min)"
    },
}


def _info(args: argparse.Namespace) -> CommandResult:
    from scarapid import _runtime
    from scarapid._build import DIGEST, manifest, models  # loads the compiled extension: not at start-up
    from scarapid._io import CommandResult  # these load NumPy: not at start-up
    from scarapid._version import __version__  # reads the installed metadata: not at start-up
    from scarapid.scenario.loops import closed_loops

    m = manifest()
    data: JSONDict = {"version": __version__, "manifest_digest": DIGEST, "casadi_version": m["casadi_version"],
                      "models": {}}
    lines = [f"scarapid {__version__}", f"manifest digest {DIGEST}", f"generated with CasADi {m['casadi_version']}"]
    warnings: list[str] = []
    installed: str | None
    try:
        import casadi  # optional (the codegen extra): only its version is read

        installed = casadi.__version__  # type: ignore[attr-defined]  # casadi's bundled stubs omit __version__
    except ImportError:
        installed = None
    data["casadi_installed"] = installed
    data["casadi_matches"] = None if installed is None else installed == m["casadi_version"]
    lines.append(
        "installed CasADi: none (not needed to run the compiled kernels; `make generate`/`make check` need "
        f"casadi=={m['casadi_version']}: pip install 'scarapid[codegen]')"
        if installed is None
        else f"installed CasADi {installed} ({'matches' if data['casadi_matches'] else 'differs'})"
    )
    if installed is not None and installed != m["casadi_version"]:
        warnings.append(
            f"warning: installed CasADi {installed} differs from {m['casadi_version']}, which generated the "
            "compiled code; the kernels are unaffected, but `make generate`/`make check` need "
            f"casadi=={m['casadi_version']} (pip install 'scarapid[codegen]')"
        )
    data["warnings"] = warnings
    for w in warnings:
        print(f"scarapid: {w}", file=sys.stderr)
    shipped = closed_loops()
    lines.append(f"closed loops of the other reference and controller kinds: compiled on first use, cached in "
                 f"{_runtime.cache_dir()}")
    data["on_demand_cache_dir"] = str(_runtime.cache_dir())
    for name, model in models().items():
        presets = model["presets"]
        params = [
            {
                "name": p["name"],
                "unit": p["unit"],
                "doc": p["doc"],
                "defaults": {k: v[p["name"]] for k, v in presets.items()},
            }
            for p in model["params"]
        ]
        funcs = {
            fname: {
                "doc": f["doc"],
                "inputs": {i["name"]: i["shape"] for i in f["inputs"]},
                "outputs": {o["name"]: o["shape"] for o in f["outputs"]},
            }
            for fname, f in model["functions"].items()
        }
        pairs = sorted({(k[1], k[2]) for k in shipped if k[0] == name})
        data["models"][name] = {"doc": model["doc"], "angles": model["angles"], "params": params,
                                "derived": model["derived"], "functions": funcs,
                                "closed_loops_shipped": [list(pair) for pair in pairs]}
        lines.append(f"\nmodel {name}: {model['doc']} ({model['angles']} angles)")
        lines.append("  parameters (" + ", ".join(f"default {k}" for k in presets) + "):")
        for p in params:
            vals = "  ".join(f"{v:>10.6g}" for v in p["defaults"].values())
            lines.append(f"    {p['name']:<8} {vals}  {p['unit']:<10} {p['doc']}")
        for conv, rules in model["derived"].items():
            for r in rules:
                lines.append(
                    f"  derived ({conv}): {r['name']} = {r['factor']:.6g} * {' * '.join(r['of'])} ({r['doc']})"
                )
        if pairs:
            refs = sorted({r for r, _ in pairs})
            lines.append("  closed loops shipped: " + "; ".join(
                f"{r} with {', '.join(c for rr, c in pairs if rr == r)}" for r in refs))
        lines.append(f"  functions ({len(funcs)}):")
        for fname, f in funcs.items():
            sig = ", ".join(f"{k}{tuple(v)}" for k, v in f["inputs"].items())
            lines.append(f"    {fname}({sig}): {f['doc']}")
    return CommandResult(data, "\n".join(lines))


def _report(args: argparse.Namespace) -> CommandResult:
    from scarapid.report import build_report  # loads the compiled extension and the papers: not at start-up

    return build_report(sections=args.only, lmi=not args.no_lmi)


def _run(args: argparse.Namespace) -> CommandResult:
    from scarapid._io import CommandResult, figure_writer, json_writer, jsonable  # NumPy: not at start-up
    from scarapid.kernels import declarations, signature  # these load the compiled extension: not at start-up
    from scarapid.scenario import load_scenario

    sc = load_scenario(*scenario_source(args))
    res = sc.run()
    full = res.to_dict()
    decl = declarations(signature(sc.plan.rhs).model)  # the loop's (a loop built on demand declares its own)
    # the gains the run used, designed (pole placement, Riccati) or given, by the law's parameter names
    used = {n: {"value": v, "unit": decl[n]["unit"]} for n, v in sc.controller.params(sc).items()}
    controller = {"kind": sc.controller.kind, "params": used}
    report = getattr(sc.controller, "design_report", None)
    design = None if report is None else report(sc)
    if design is not None:  # the robust design: its (rho, eta) and its certificate
        controller["design"] = design
    data = {"metrics": full["metrics"], "scenario": full["scenario"], "digest": full["digest"],
            "controller": controller}
    name = sc.name or "scenario"
    text = f"{res!r}\n" + "\n".join(f"  {k}: {v}" for k, v in jsonable(res.metrics).items())
    if used:
        text += f"\n  controller ({sc.controller.kind}): " + ", ".join(
            f"{n} = {u['value']:.6g}" + ("" if u["unit"] in ("", "1") else f" {u['unit']}") for n, u in used.items()
        )
    if design is not None:
        cert = design["certificate"]
        text += (f"\n  robust design: (rho, eta) = ({design['rho']:.6g}, {design['eta']:.6g}); decay rate "
                 f"{cert['decay_rate_per_s']:.6g} 1/s certified by the LMI on {cert['n_design_samples']} sampled "
                 f"loops, {cert['verified_decay_rate_per_s']:.6g} 1/s on {cert['n_verify_samples']} random samples")
    record = {**data, "stats": full["stats"], "rhs": full["rhs"]}
    files = {f"{name}.json": json_writer(record),
             f"{name}.png": figure_writer(res.plot)}
    return CommandResult(data, text, files)


def _family_table(path: str) -> JSONDict | None:
    """The ``[family]`` table of a file that holds only that table, else None (a scenario file).

    For testing the run-time build until scenarios name such families: a family by its builder."""
    import tomllib

    try:
        with open(path, "rb") as fh:
            data = tomllib.load(fh)
    except (OSError, tomllib.TOMLDecodeError):
        return None  # the scenario loader says what is wrong with it
    table = data.get("family")
    return table if set(data) == {"family"} and isinstance(table, dict) else None


def _build(args: argparse.Namespace) -> CommandResult:
    from scarapid import _runtime  # these load the compiled extension: not at start-up
    from scarapid._build import core, manifest
    from scarapid._io import CommandResult

    table = _family_table(args.scenario) if args.scenario is not None and args.preset is None else None
    if table is not None:
        rep = _runtime.build(_runtime.Family.from_mapping(table), rebuild=args.rebuild)
        how = f"built in {rep['build_s']:.2f} s" if rep["built"] else "loaded from the cache"
        text = (f"{len(rep['functions'])} functions, {how} (scalar and {rep['isa']} tables), cache key "
                f"{rep['cache_key']}, in {_runtime.cache_dir()}")
        return CommandResult(rep, text)
    from scarapid.scenario import load_scenario
    from scarapid.scenario.loops import on_demand

    sc = load_scenario(*scenario_source(args))
    rhs = sc.plan.rhs  # a closed loop that is not shipped is built (or loaded) here
    loop = on_demand(rhs)
    if loop is not None:
        how = f"built in {loop['build_s']:.2f} s" if loop["built"] else "loaded from the cache"
        return CommandResult(loop, f"{sc.name or 'the scenario'}: its closed loop {rhs} is compiled on demand: "
                             f"{len(loop['functions'])} functions, {how} (scalar and {loop['isa']} tables), cache "
                             f"key {loop['cache_key']}, in {_runtime.cache_dir()}")
    model = sc.arm.name
    functions = sorted(manifest()["models"][model]["functions"]) if model in manifest()["models"] else []
    data = {"cache_key": None, "built": False, "build_s": 0.0, "functions": functions, "isa": str(core.isa())}
    return CommandResult(data, f"{sc.name or 'the scenario'}: its arm {model} is shipped in the wheel "
                         f"({len(functions)} functions, {data['isa']} tables); nothing to build")


def _cache(args: argparse.Namespace) -> CommandResult:
    from scarapid import _runtime  # loads the compiled extension: not at start-up
    from scarapid._io import CommandResult

    where = str(_runtime.cache_dir())
    if args.action == "clear":
        n = _runtime.cache_clear()
        return CommandResult({"cache_dir": where, "removed": n}, f"removed {n} entries from {where}")
    entries = _runtime.cache_list()
    lines = [f"{where}: {len(entries)} entries"]
    for e in entries:
        if e["intact"]:
            lines.append(f"  {e['cache_key']}  {e['prefix']}  {e['family']['builder']}  {e['functions']} functions  "
                         f"{e['isa']}  built in {e['build_s']:.2f} s  {e['bytes'] / 1e6:.2f} MB")
        else:
            lines.append(f"  {e['cache_key']}  damaged (rebuilt when next needed)  {e['bytes'] / 1e6:.2f} MB")
    return CommandResult({"cache_dir": where, "entries": entries}, "\n".join(lines))


def _presets(args: argparse.Namespace) -> CommandResult:
    from scarapid._io import CommandResult  # loads NumPy: not to build the parser (start-up time)

    d = describe()
    width = max(map(len, d), default=0)
    return CommandResult({"presets": d}, "\n".join(f"{k:<{width}}  {v}" for k, v in d.items()))


class HelpFormatter(argparse.HelpFormatter):
    """Help that shows every option's default.

    An option's help ends with its argparse default, or with the value it
    stands for when that is computed (an action with ``default_from``, a
    function returning the text, such as a preset's value), unless the help
    already says what the default is.
    """

    def _get_help_string(self, action: argparse.Action) -> str:
        text = action.help or ""
        if not action.option_strings or "default" in text or action.help is argparse.SUPPRESS:
            return text
        lazy = getattr(action, "default_from", None)
        if lazy is not None:
            return f"{text} (default: {lazy()})".replace("%", "%%")
        if action.default is None or action.default is False or action.default is argparse.SUPPRESS:
            return text
        return f"{text} (default: %(default)s)"


class VersionAction(argparse._VersionAction):
    """``--version``: the installed version, read when asked for (the package's metadata: start-up time)."""

    def __call__(self, parser: argparse.ArgumentParser, namespace: argparse.Namespace,
                 values: str | Sequence[Any] | None, option_string: str | None = None) -> None:
        from scarapid._version import __version__

        self.version = f"scarapid {__version__}"
        super().__call__(parser, namespace, values, option_string)  # prints it and exits


class Parser(argparse.ArgumentParser):
    """An argument parser whose errors are one line (the package's error contract), exit code 2.

    With ``--json`` on the command line (:attr:`json_errors`), the error is a
    JSON object ``{"error": ..., "kind": "usage"}`` instead.
    """

    #: print errors as JSON (set by :func:`main` when ``--json`` is given)
    json_errors = False

    def __init__(self, *args: Any, **kwargs: Any) -> None:  # argparse.ArgumentParser's own arguments
        kwargs.setdefault("formatter_class", HelpFormatter)
        super().__init__(*args, **kwargs)

    def error(self, message: str) -> NoReturn:
        text = f"{message} (see {self.prog} --help)"
        if Parser.json_errors:
            self.exit(2, json.dumps({"error": text, "kind": "usage"}) + "\n")
        self.exit(2, f"scarapid: error: {text}\n")


def build_parser(command: str | None = None) -> argparse.ArgumentParser:
    """The argument parser of ``scarapid`` with every command group.

    Parameters
    ----------
    command : str, optional
        The command that runs: every other command is listed, with its help, but gets no options, so
        that its modules are not imported (start-up time). Default: every command complete.
    """

    def complete(name: str) -> bool:
        return command is None or command == name

    common = Parser(add_help=False)
    common.add_argument("--json", action="store_true",
                        help="print the result as JSON on stdout, and errors as JSON on stderr")
    common.add_argument("--debug", action="store_true", help="show tracebacks")
    common.add_argument("--quiet", action="store_true",
                        help="no progress display (shown on stderr only when stderr is a terminal)")
    ap = Parser(prog="scarapid", description=DESCRIPTION)
    ap.add_argument("--version", action=VersionAction)
    ap.add_argument("--debug", action="store_true", help="show tracebacks")
    sub = ap.add_subparsers(dest="command", required=True, metavar="COMMAND")
    p = sub.add_parser("info", parents=[common], help="models, functions, parameters and the manifest digest")
    p.set_defaults(func=_info)
    hlp = "reproduce both papers' designs into a report, figures and metrics.json (make demo)"
    p = sub.add_parser("report", parents=[common], help=hlp, description=hlp)
    if complete("report"):
        from scarapid.report import SECTIONS  # loads the compiled extension: only for the report command

        p.add_argument("--out", default="results", help="output directory, written all or nothing")
        p.add_argument("--only", nargs="*", default=None, choices=tuple(SECTIONS), metavar="SECTION",
                       help=f"sections to include, of {', '.join(SECTIONS)} (default: all)")
        p.add_argument("--no-lmi", action="store_true",
                       help="skip the LMI certificate of the Ngamsom section (skipped with a note anyway when "
                       "the lmi extra, cvxpy and clarabel, is not installed)")
    p.set_defaults(func=_report)
    p = sub.add_parser("run", parents=[common], help="run a scenario (TOML file or --preset) in compiled code")
    add_scenario_args(p, names())
    p.set_defaults(func=_run)
    p = sub.add_parser("presets", parents=[common], help="list the shipped scenario presets")
    p.set_defaults(func=_presets)
    hlp = "build ahead of time what a scenario needs (a family the wheel does not ship is compiled and cached)"
    p = sub.add_parser("build", parents=[common], help=hlp, description=hlp)
    p.add_argument("scenario", nargs="?", help="scenario file (.toml); give it or --preset")
    p.add_argument("--preset", choices=tuple(names()), help="a shipped preset instead of a file (default: none)")
    p.add_argument("--set", action="append", metavar="SECTION.KEY=VALUE",
                   help="override one key (TOML value), as for run; repeatable (default: none)")
    p.add_argument("--rebuild", action="store_true", help="build anew even if the cache holds the entry")
    p.set_defaults(func=_build)
    hlp = "list or clear the cache of families built at run time (SCARAPID_CACHE, else the user cache directory)"
    p = sub.add_parser("cache", parents=[common], help=hlp, description=hlp)
    p.add_argument("action", choices=("list", "clear"), help="list the entries, or remove them all")
    p.set_defaults(func=_cache)
    for mod, commands in GROUPS.items():
        if any(complete(name) for name in commands):
            importlib.import_module(mod).register(sub, common)
        else:
            for name, text in commands.items():
                sub.add_parser(name, help=text)
    return ap


def _command(argv: list[str]) -> str:
    """The command ``argv`` runs: its first word that is not an option (the program's options take no value)."""
    return next((a for a in argv if not a.startswith("-")), "")


def _error(exc: BaseException, as_json: bool) -> int:
    """Print ``exc`` as one line on stderr (a JSON object with ``as_json``); the exit code 2."""
    if as_json:
        print(json.dumps({"error": str(exc), "kind": type(exc).__name__}), file=sys.stderr)
    else:
        print(f"scarapid: error: {exc}", file=sys.stderr)
    return 2


def _stdout_gone() -> int:
    """The reader of stdout went away (``scarapid info | head``): stop quietly, exit code 0."""
    devnull = os.open(os.devnull, os.O_WRONLY)  # later flushes (at exit) go nowhere instead of failing
    os.dup2(devnull, sys.stdout.fileno())
    return 0


def _interrupt_handled() -> None:
    """Clear CPython's record of a KeyboardInterrupt that left code run by ``exec`` of a string.

    CPython marks such an interrupt as unhandled even when a caller catches it, and under
    ``python -m`` the interpreter then ends by killing itself with SIGINT (exit status -2 instead
    of the 130 returned). The standard library and SciPy build code with ``exec`` while modules
    import (``dataclasses``, SciPy's array API layer), so a Ctrl-C that lands there is caught
    here and still killed the process. Executing a string resets the record.
    """
    exec("", {})


def main(argv: list[str] | None = None) -> int:
    """Run the command line with ``argv`` (default: ``sys.argv[1:]``); returns the exit code.

    Parameters
    ----------
    argv : list of str, optional
        The arguments after the program name.
    """
    argv = sys.argv[1:] if argv is None else argv
    debug, as_json = "--debug" in argv, "--json" in argv
    Parser.json_errors = as_json
    try:
        command = _command(argv)
        for mod, commands in GROUPS.items():  # the group that runs may rewrite values argparse would misread
            if command in commands:
                normalize = getattr(importlib.import_module(mod), "normalize_argv", None)
                argv = normalize(argv) if normalize else argv
        ap = build_parser(command)
        try:
            args = ap.parse_args(argv)
        except SystemExit as stop:  # usage errors (already printed, one line), --help, --version
            return stop.code if isinstance(stop.code, int) else 2
        from scarapid._io import check_out_dir, jsonable, write_outputs  # loads NumPy: not for --help (start-up time)

        _progress.configure(_progress.wanted(getattr(args, "quiet", False)))
        out = getattr(args, "out", None)
        if out is not None:
            out = check_out_dir(out)  # before any computation
        result = args.func(args)
        written = write_outputs(out, result.files) if out is not None and result.files else []
    except ScarapidError as exc:
        if debug:
            raise
        return _error(exc, as_json)
    except ModuleNotFoundError as exc:  # a package imported at module level (python-control, matplotlib, ...)
        if debug or (exc.name or "").split(".")[0] == "scarapid":  # a module of ours missing is a broken install
            raise
        return _error(missing_dependency(exc), as_json)
    except KeyboardInterrupt:  # Ctrl-C, in Python or in a compiled loop: nothing was written
        if debug:
            raise
        _interrupt_handled()
        print("scarapid: interrupted", file=sys.stderr)
        return 130
    except OSError as exc:  # a full disk, a read-only or vanished output directory: one line, not a traceback
        if debug or isinstance(exc, BrokenPipeError):
            raise
        where = f" ({exc.filename})" if exc.filename else ""
        what = os.strerror(exc.errno) if exc.errno else exc.strerror or str(exc)  # (not a library's wrapping of it)
        return _error(OSError(f"{what}{where}"), as_json)
    finally:
        Parser.json_errors = False
    try:
        for note in result.notes:
            print(f"scarapid: note: {note}", file=sys.stderr)
        if getattr(args, "json", False):
            print(json.dumps(jsonable({**result.data, **({"notes": result.notes} if result.notes else {})}),
                             indent=2, sort_keys=False, allow_nan=False))
        else:
            text = result.text + "".join(f"\nwrote {f}" for f in written)
            if text:
                print(text)
        sys.stdout.flush()
    except BrokenPipeError:
        return _stdout_gone()
    return int(result.exit_code)


if __name__ == "__main__":
    sys.exit(main())
