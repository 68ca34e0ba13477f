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

For every (model, controller) of those families the same step on a reference given as an input,
``<model>_<ctrl>_ref_step(t, y, m, r, p)`` with r = (q_ref, qd_ref, qdd_ref) in the arm's joint
coordinates (:meth:`codegen.models.closed_loop._Builder.reference_input_step`: the same code with
the reference's motion replaced by r), is emitted the same way as ``<model>_<ctrl>_ref_kernel(t,
y, m, r, p)``, recorded in the section's ``ref_kernels``; the model's own C never holds it.

``render(derived, sha256, models)`` returns the files and the manifest section; nothing here runs
at export time.
"""

from __future__ import annotations

import os
import re
import tempfile
from pathlib import Path

import casadi as ca

from .derive import CODEGEN_OPTIONS, FUNCTION_OPTIONS, DerivationError, check
from .models.closed_loop import MEMORY
from .models.spec import ModelSpec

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
    """``step(..., p)`` (``(t, y, m, p)``, or ``(t, y, m, r, p)``) as ``name(..., p_used)``: only the
    entries of its last input p it depends on.

    Returns the function and the names of its p entries (in the step's order).
    """
    *ins, p = step.sx_in()
    outs = step.call([*ins, p])
    joined = ca.vertcat(*outs)
    used = [i for i in range(p.numel()) if ca.depends_on(joined, p[i])]
    pc = ca.SX.sym("p", len(used))
    full = ca.SX.zeros(p.numel())
    for j, i in enumerate(used):
        full[i] = pc[j]
    f = ca.Function(name, [*ins, pc], step.call([*ins, full]), step.name_in(),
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


#: the reference input of a ``ref_kernel``: q_ref, qd_ref, qdd_ref per joint, in the arm's joint coordinates
REFERENCE_INPUT = ("q_ref1", "q_ref2", "qd_ref1", "qd_ref2", "qdd_ref1", "qdd_ref2")


def _emit_kernel(f: ca.Function, stem: str, sha256) -> tuple[str, dict]:
    """The C of kernel ``f`` (named ``<stem>_kernel``) and its manifest entry's common part."""
    name = f.name()
    text = _emit(f)
    if stem in text.replace(name, ""):  # the exporter renames the kernel by this one prefix
        raise DerivationError(f"{name}: every mention of {stem} in the kernel must start with {name}")
    path = f"{DIRECTORY}/{name}.c"
    return text, {"file": path, "function": name, "work": _work_sizes(text, name),
                  "serialized_sha256": sha256(f.serialize())}


def _used_inputs(f: ca.Function, name: str, names: tuple[str, ...]) -> list[str]:
    """The entries of ``f``'s input ``name`` (named ``names``) its outputs depend on."""
    ins = f.sx_in()
    x = ins[f.index_in(name)]
    joined = ca.vertcat(*f.call(ins))
    return [n for i, n in enumerate(names) if ca.depends_on(joined, x[i])]


def _reference_input_steps(model: ModelSpec, controllers: tuple[str, ...]) -> dict[str, object]:
    """controller -> the checked ``<model>_<controller>_ref_step`` GenFunction of ``model``."""
    if model.reference_input_steps is None:
        raise DerivationError(f"{model.name}: exported controllers need the model's reference_input_steps")
    out = {}
    for c, g in zip(controllers, model.reference_input_steps(controllers), strict=True):
        g = check(model, g)
        if g.function.name() != f"{model.name}_{c}_ref_step" or g.function.name_in() != ["t", "y", "m", "r", "p"]:
            raise DerivationError(f"{g.function.name()}: not {model.name}_{c}_ref_step(t, y, m, r, p)")
        out[c] = g
    return out


def render(derived: dict[str, dict], sha256, models: tuple[ModelSpec, ...]) -> tuple[dict[str, str], dict]:
    """({generated/ path: text}, the manifest's ``export`` section) for every exported family and,
    in ``ref_kernels``, every exported (model, controller) on a reference input."""
    files: dict[str, str] = {}
    kernels = {}
    controllers: dict[str, list[str]] = {}
    for model, family, cl in _families(derived):
        g = derived[model][cl["step"]]
        f, params = kernel(g.function, g.params, f"{family}_kernel")
        text, entry = _emit_kernel(f, family, sha256)
        files[entry["file"]] = text
        kernels[family] = {
            **entry,
            "step": cl["step"],
            "model": model,
            "reference": cl["reference"],
            "controller": cl["controller"],
            "params": list(params),
            "memory": [f"{m}{k}" for m in MEMORY for k in (1, 2)],
        }
        controllers.setdefault(model, [])
        if cl["controller"] not in controllers[model]:
            controllers[model].append(cl["controller"])
    ref_kernels = {}
    for m in models:
        if m.name not in controllers:
            continue
        for c, g in _reference_input_steps(m, tuple(controllers[m.name])).items():
            stem = f"{m.name}_{c}_ref"
            f, params = kernel(g.function, g.params, f"{stem}_kernel")
            text, entry = _emit_kernel(f, stem, sha256)
            files[entry["file"]] = text
            ref_kernels[stem] = {
                **entry,
                "step": g.function.name(),
                "model": m.name,
                "controller": c,
                "params": list(params),
                "memory": [f"{k}{j}" for k in MEMORY for j in (1, 2)],
                "reference_input": list(REFERENCE_INPUT),
                "reference_input_used": _used_inputs(f, "r", REFERENCE_INPUT),
            }
    section = {"codegen_options": EXPORT_OPTIONS, "not_exported": list(NOT_EXPORTED), "kernels": kernels,
               "ref_kernels": ref_kernels}
    return files, section
