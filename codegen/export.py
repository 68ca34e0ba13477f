"""Standalone C kernels of the digital controllers, for ``scarapid export`` (generated/export/).

For every closed-loop family ``<model>_<ref>_<ctrl>`` with a controller to export (every
controller but ``none``), the family's digital controller step
``<model>_<ref>_<ctrl>_digital_step(t, y, m, p)`` is emitted once more on its own, as
``<family>_kernel(t, y, m, p)``, whose ``p`` holds only the parameters the step depends on
(the gains, limits, sample time, the reference and, for model-based laws, the arm): the same
CasADi expression graph as the simulation's step, with the unused entries of the closed loop's
parameter vector dropped. Each kernel is one C file that needs only ``math.h`` and no
allocation (its work sizes are recorded); it is precision-generic through CasADi's
``casadi_real`` macro, so one file serves ``double`` and ``float``. Every exported symbol starts
with ``<family>_kernel``, which the exporter renames to the user's controller name, so several
exported controllers link into one program.

``render(derived)`` returns the files and the manifest section; nothing here runs at export time.
"""

from __future__ import annotations

import os
import re
import tempfile
from pathlib import Path

import casadi as ca

from .derive import CODEGEN_OPTIONS, FUNCTION_OPTIONS, DerivationError
from .models.closed_loop import MEMORY

#: the code generator's options for the kernels: the project's, without a header (the exported
#: controller's own header declares what a user calls) and without the DLL-export block
EXPORT_OPTIONS = {**CODEGEN_OPTIONS, "with_export": False, "with_header": False}
DIRECTORY = "export"
#: controllers with nothing to run on a controller board
NOT_EXPORTED = ("none",)
_WORK = re.compile(r"_work\(casadi_int \*sz_arg, casadi_int\* sz_res, casadi_int \*sz_iw, casadi_int \*sz_w\) \{\n"
                   r"  if \(sz_arg\) \*sz_arg = (\d+);\n  if \(sz_res\) \*sz_res = (\d+);\n"
                   r"  if \(sz_iw\) \*sz_iw = (\d+);\n  if \(sz_w\) \*sz_w = (\d+);\n")


def _families(derived: dict[str, dict]) -> list[tuple[str, str, dict]]:
    """(model, family, closed-loop entry) of every digital closed loop with a controller to export."""
    out = []
    for model, functions in derived.items():
        for g in functions.values():
            cl = g.meta.get("closed_loop")
            if cl and cl.get("digital") and cl["controller"] not in NOT_EXPORTED:
                out.append((model, cl["step"].removesuffix("_digital_step"), cl))
    return out


def kernel(step, params: tuple[str, ...], name: str) -> tuple[ca.Function, tuple[str, ...]]:
    """``step(t, y, m, p)`` as ``name(t, y, m, p_used)``: only the entries of p it depends on.

    Returns the function and the names of its p entries (in the closed loop's order).
    """
    t, y, m, p = step.sx_in()
    outs = step.call([t, y, m, p])
    joined = ca.vertcat(*outs)
    used = [i for i in range(p.numel()) if ca.depends_on(joined, p[i])]
    pc = ca.SX.sym("p", len(used))
    full = ca.SX.zeros(p.numel())
    for j, i in enumerate(used):
        full[i] = pc[j]
    f = ca.Function(name, [t, y, m, pc], step.call([t, y, m, full]), ["t", "y", "m", "p"],
                    step.name_out(), dict(FUNCTION_OPTIONS))
    if f.has_free():
        raise DerivationError(f"{name}: free symbols {f.get_free()}")
    return f, tuple(params[i] for i in used)


def _emit(f: ca.Function) -> str:
    stem = f.name()
    cg = ca.CodeGenerator(f"{stem}.c", dict(EXPORT_OPTIONS))
    cg.add(f)
    with tempfile.TemporaryDirectory() as tmp:
        cg.generate(tmp + os.sep)
        return (Path(tmp) / f"{stem}.c").read_text()


def _work_sizes(text: str, name: str) -> dict[str, int]:
    """The work sizes the generated code reports (its ``<name>_work``), or DerivationError."""
    found = [m for m in _WORK.finditer(text) if text[: m.start()].endswith(f"int {name}")]
    if len(found) != 1:
        raise DerivationError(f"{name}: the generated work-size function has an unexpected form")
    return dict(zip(("sz_arg", "sz_res", "sz_iw", "sz_w"), map(int, found[0].groups())))


def render(derived: dict[str, dict], sha256) -> tuple[dict[str, str], dict]:
    """({generated/ path: text}, the manifest's ``export`` section) for every exported family."""
    files: dict[str, str] = {}
    kernels = {}
    for model, family, cl in _families(derived):
        g = derived[model][cl["step"]]
        name = f"{family}_kernel"
        f, params = kernel(g.function, g.params, name)
        text = _emit(f)
        if family in text.replace(name, ""):  # the exporter renames the kernel by this one prefix
            raise DerivationError(f"{name}: every mention of {family} in the kernel must start with {name}")
        path = f"{DIRECTORY}/{name}.c"
        files[path] = text
        kernels[family] = {
            "file": path,
            "function": name,
            "step": cl["step"],
            "model": model,
            "reference": cl["reference"],
            "controller": cl["controller"],
            "params": list(params),
            "memory": [f"{m}{k}" for m in MEMORY for k in (1, 2)],
            "work": _work_sizes(text, name),
            "serialized_sha256": sha256(f.serialize()),
        }
    section = {"codegen_options": EXPORT_OPTIONS, "not_exported": list(NOT_EXPORTED), "kernels": kernels}
    return files, section
