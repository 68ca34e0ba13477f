"""The ``scarapid`` command line. Parses arguments and calls the public API; no numerics here.

Every command accepts ``--json`` and returns a payload (a dict) that is printed
either as JSON or as text. A :class:`~scarapid.errors.ScarapidError` becomes a
one-line message and exit code 2 (a traceback only with ``--debug``).
"""

from __future__ import annotations

import argparse
import importlib
import json
import sys
from dataclasses import dataclass, field

from scarapid.errors import ScarapidError

#: modules that add a command group with ``register(subparsers, common)``
GROUPS: tuple[str, ...] = ("scarapid.zhang.cli", "scarapid.ngamsom.cli")


@dataclass
class Output:
    """What a command returns: machine-readable data and its human rendering."""

    data: dict
    text: str = ""
    files: list = field(default_factory=list)


def _info(args) -> Output:
    from scarapid import __version__
    from scarapid._build import DIGEST, manifest

    m = manifest()
    data = {"version": __version__, "manifest_digest": DIGEST, "casadi_version": m["casadi_version"], "models": {}}
    lines = [f"scarapid {__version__}", f"manifest digest {DIGEST}", f"generated with CasADi {m['casadi_version']}"]
    warnings = []
    try:
        import casadi

        installed = casadi.__version__
    except ImportError:
        installed = None
    data["casadi_installed"] = installed
    if installed is not None and installed != m["casadi_version"]:
        warnings.append(
            f"warning: installed CasADi {installed} differs from {m['casadi_version']}, which generated the "
            "compiled code; the kernels are unaffected, but `make generate`/`make check` need "
            f"casadi=={m['casadi_version']} (pip install 'scarapid[codegen]')"
        )
    data["warnings"] = warnings
    for w in warnings:
        print(f"scarapid: {w}", file=sys.stderr)
    for name, model in m["models"].items():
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
        data["models"][name] = {"doc": model["doc"], "params": params, "functions": funcs}
        lines.append(f"\nmodel {name}: {model['doc']}")
        lines.append("  parameters (" + ", ".join(f"default {k}" for k in presets) + "):")
        for p in params:
            vals = "  ".join(f"{v:>10.6g}" for v in p["defaults"].values())
            lines.append(f"    {p['name']:<8} {vals}  {p['unit']:<10} {p['doc']}")
        lines.append(f"  functions ({len(funcs)}):")
        for fname, f in funcs.items():
            sig = ", ".join(f"{k}{tuple(v)}" for k, v in f["inputs"].items())
            lines.append(f"    {fname}({sig}): {f['doc']}")
    return Output(data, "\n".join(lines))


def _report(args) -> Output:
    from scarapid.report import write_report

    path, metrics = write_report(args.out, sections=args.only)
    return Output({"report": str(path), "metrics": metrics}, f"wrote {path}", files=[str(path)])


def build_parser() -> argparse.ArgumentParser:
    from scarapid import __version__

    common = argparse.ArgumentParser(add_help=False)
    common.add_argument("--json", action="store_true", help="print the result as JSON")
    common.add_argument("--debug", action="store_true", help="show tracebacks")
    ap = argparse.ArgumentParser(prog="scarapid", description="SCARA mechanics and PID design from compiled kernels")
    ap.add_argument("--version", action="version", version=f"scarapid {__version__}")
    ap.add_argument("--debug", action="store_true", help="show tracebacks")
    sub = ap.add_subparsers(dest="command", required=True)
    p = sub.add_parser("info", parents=[common], help="models, functions, parameters and the manifest digest")
    p.set_defaults(func=_info)
    p = sub.add_parser("report", parents=[common], help="reproduce both designs into a report (make demo)")
    p.add_argument("--out", default="results", help="output directory (default: results)")
    p.add_argument("--only", nargs="*", default=None, help="section names to include (default: all)")
    p.set_defaults(func=_report)
    for mod in GROUPS:
        importlib.import_module(mod).register(sub, common)
    return ap


def main(argv: list[str] | None = None) -> int:
    argv = sys.argv[1:] if argv is None else argv
    debug = "--debug" in argv
    for mod in GROUPS:  # groups may rewrite option values that argparse would misread
        normalize = getattr(importlib.import_module(mod), "normalize_argv", None)
        argv = normalize(argv) if normalize else argv
    try:
        ap = build_parser()
        args = ap.parse_args(argv)
        out = args.func(args)
    except ScarapidError as exc:
        if debug:
            raise
        print(f"scarapid: error: {exc}", file=sys.stderr)
        return 2
    if getattr(args, "json", False):
        print(json.dumps(out.data, indent=2, sort_keys=False, allow_nan=False))
    elif out.text:
        print(out.text)
    return 0


if __name__ == "__main__":
    sys.exit(main())
