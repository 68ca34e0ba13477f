"""``make demo``: reproduce the designs into results/report.md, PNG figures and metrics.json.

A section is a module with ``TITLE`` and ``section() -> (markdown, metrics, files)``;
``files`` maps file names to writers (see :mod:`scarapid._io`), and the markdown
refers to the figures by file name. Everything is computed first; the command
line then writes every file into ``--out`` all or nothing.
"""

from __future__ import annotations

import importlib
import inspect
from collections.abc import Sequence

from scarapid import _progress
from scarapid._build import DIGEST, manifest
from scarapid._io import CommandResult, Writer, json_writer
from scarapid._typing import JSONDict
from scarapid._version import __version__
from scarapid.errors import ParameterError

#: report sections in order: short name -> module
SECTIONS: dict[str, str] = {
    "foundation": "scarapid.sections.foundation",
    "zhang": "scarapid.sections.zhang",
    "ngamsom": "scarapid.sections.ngamsom",
    "digital": "scarapid.sections.digital",
}


def build_report(sections: Sequence[str] | None = None, *, lmi: bool = True) -> CommandResult:
    """Run the sections; the result's files are report.md, metrics.json and every figure.

    Parameters
    ----------
    sections : list of str, optional
        Names of the sections to include (default: all of :data:`SECTIONS`).
    lmi : bool
        Compute the LMI certificate of the Ngamsom section (it needs the
        ``lmi`` extra; without it the line is skipped with a note).
    """
    import matplotlib

    matplotlib.use("Agg")

    names = list(SECTIONS) if not sections else list(sections)
    unknown = [n for n in names if n not in SECTIONS]
    if unknown:
        raise ParameterError(f"unknown report section(s) {unknown}; available: {', '.join(SECTIONS)}")
    modules = [importlib.import_module(SECTIONS[n]) for n in names]
    parts = [
        "# scarapid report",
        "",
        f"scarapid {__version__}; generated code manifest digest `{DIGEST}` "
        f"(CasADi {manifest()['casadi_version']}). Every number below was computed by the compiled kernels "
        "in this run; the papers' printed values are quoted beside ours where they exist.",
    ]
    metrics: JSONDict = {"manifest_digest": DIGEST, "version": __version__}
    files: dict[str, Writer] = {}
    notes: list[str] = []
    options = {"lmi": bool(lmi)}
    with _progress.bar(len(names), "report", unit="section") as pb:
        for name, mod in zip(names, modules):
            pb.set_postfix_str(name)
            accepted = inspect.signature(mod.section).parameters
            md, m, f = mod.section(**{k: v for k, v in options.items() if k in accepted})
            parts += ["", f"## {mod.TITLE}", "", md.strip()]
            notes += m.pop("notes", [])
            metrics[name] = m
            files.update(f)
            pb.update(1)
    if notes:
        parts[3:3] = ["", *(f"> Note: {n}" for n in notes)]
        metrics["notes"] = notes
    text = "\n".join(parts) + "\n"
    files["report.md"] = lambda path: path.write_text(text)
    files["metrics.json"] = json_writer(metrics)
    return CommandResult({"report": "report.md", "metrics": metrics}, f"report with sections {', '.join(names)}",
                         files, notes)
