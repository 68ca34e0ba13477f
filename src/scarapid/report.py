"""``make demo``: reproduce the designs into results/report.md, PNG figures and metrics.json.

A section is a module with ``TITLE`` and ``section(out: Path) -> (markdown, metrics)``;
it writes its figures into ``out`` and refers to them by file name.
"""

from __future__ import annotations

import importlib
import json
from pathlib import Path

from scarapid.errors import ParameterError

#: report sections in order: short name -> module
SECTIONS: dict[str, str] = {
    "foundation": "scarapid.sections.foundation",
    "zhang": "scarapid.sections.zhang",
    "ngamsom": "scarapid.sections.ngamsom",
}


def write_report(out, sections=None) -> tuple[Path, dict]:
    """Run the sections and write report.md and metrics.json into ``out``."""
    import matplotlib

    matplotlib.use("Agg")
    from scarapid import __version__
    from scarapid._build import DIGEST, manifest

    names = list(SECTIONS) if not sections else list(sections)
    unknown = [n for n in names if n not in SECTIONS]
    if unknown:
        raise ParameterError(f"unknown report section(s) {unknown}; available: {', '.join(SECTIONS)}")
    modules = [importlib.import_module(SECTIONS[n]) for n in names]
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    parts = [
        "# scarapid report",
        "",
        f"scarapid {__version__}; generated code manifest digest `{DIGEST}` "
        f"(CasADi {manifest()['casadi_version']}). Every number below was computed by the compiled kernels "
        "in this run; the papers' printed values are quoted beside ours where they exist.",
    ]
    metrics = {"manifest_digest": DIGEST, "version": __version__}
    for name, mod in zip(names, modules):
        md, m = mod.section(out)
        parts += ["", f"## {mod.TITLE}", "", md.strip()]
        metrics[name] = m
    path = out / "report.md"
    path.write_text("\n".join(parts) + "\n")
    (out / "metrics.json").write_text(json.dumps(metrics, indent=2, sort_keys=True, allow_nan=False) + "\n")
    return path, metrics
