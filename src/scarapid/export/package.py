"""A scenario's digital controller as a standalone C99 package (``scarapid export``).

The package is built from files shipped with scarapid, without CasADi: the family's kernel
(``generated/export/<family>_kernel.c``, installed as ``scarapid/export/kernels/``, its sha256
checked against the manifest) with its symbol prefix renamed to the controller's name, made a
translation unit of its own by :func:`kernel_unit`, the kernel of ``<name>_step_ref`` (the same
step on a reference given as an input, ``<model>_<controller>_ref_kernel.c``) made another the
same way, and the templates beside this module filled with the scenario's parameters. Every
``.c`` of the package compiles alone with the strict flags, and the folder compiled as a whole is
the library (``check.c`` is the test program only with ``<NAME>_CHECK_MAIN`` defined), as IDE
projects build it. The package holds a recording of scarapid's own simulation for its test
program: the measured angles at every sample, the torque scarapid's controller held from it and
the scenario's reference at the sample (which the check feeds to ``<name>_step_ref``).

What can be exported is what the manifest lists: a family ``<model>_<reference>_<controller>``
with a shipped kernel (``manifest()["export"]["kernels"]``, see :func:`exportable`); the
controllers it lists as ``not_exported`` apply no control. The package's words for its controller
and its reference come from their classes' docstrings, the paragraph that starts "Exported as"
(:func:`export_text`), so a new controller brings its own.

When a C compiler is found, :func:`export_controller` builds the package in a scratch directory
with the strict flags, runs its check (which also times the step) and, with valgrind, counts the
step's instructions; the numbers go into the package's README, and a package that fails its own
check is never returned.
"""

from __future__ import annotations

import hashlib
import inspect
import json
import os
import platform
import re
import shutil
import subprocess
import tempfile
import tomllib
from dataclasses import dataclass, field
from importlib import resources
from pathlib import Path
from typing import Any, cast

import numpy as np

from scarapid import _io
from scarapid._build import DIGEST, manifest
from scarapid._typing import ArrayLike, FloatArray, JSONDict
from scarapid._version import __version__
from scarapid.errors import ParameterError, ScarapidError, StaleBuildError
from scarapid.kernels import declarations, evaluate, signature
from scarapid.scenario import Scenario
from scarapid.scenario.loops import ON_DEMAND, closed_loop_entry, forced, loop_key, shipped
from scarapid.simulate import simulate

#: the check's tolerance per precision: the largest torque difference from scarapid's over the
#: record, per joint, relative to the joint's peak torque (see ``FLOAT_TOLERANCE`` for float)
DOUBLE_TOLERANCE = 1e-12
#: Single precision cannot reach 1e-5 of the peak on these loops: the torque is a gain times
#: the difference of O(1 rad) angles that a float resolves to 6e-8 rad, and rounding only the
#: measured angles of the Zhang and Ngamsom records to float moves the double controller's
#: torque by 1.7e-4 and 1.5e-3 of the peak. The float check therefore replays float-representable
#: inputs (so both sides see the same measurements) and allows 1e-4 of the peak; measured on
#: both presets at 1 ms: 3.9e-5 and 2.5e-5 (README.md, "Embedded export").
FLOAT_TOLERANCE = 1e-4
PRECISIONS = {"double": DOUBLE_TOLERANCE, "float": FLOAT_TOLERANCE}
_NAME = re.compile(r"[A-Za-z][A-Za-z0-9_]*")
_C_KEYWORDS = frozenset(
    "auto break case char const continue default do double else enum extern float for goto if inline int long "
    "register restrict return short signed sizeof static struct switch typedef union unsigned void volatile while "
    "_Bool _Complex _Imaginary".split()
)
#: the paragraph of a component's docstring that words it in an exported package
_EXPORTED_AS = "Exported as "


def exportable() -> dict[str, JSONDict]:
    """The families that can be exported, ``<model>_<reference>_<controller>`` -> the manifest's entry.

    Each entry names its ``model``, ``reference`` and ``controller``, the shipped kernel's ``file``
    and ``function``, its ``params`` and ``memory`` (from the manifest, the one list).
    """
    kernels: dict[str, JSONDict] = manifest().get("export", {}).get("kernels", {})
    return kernels


def _choices() -> str:
    """What can be exported, in words, for a refusal."""
    fams = exportable().values()
    ctrl = sorted({f["controller"] for f in fams})
    ref = sorted({f["reference"] for f in fams})
    models = sorted({f["model"] for f in fams})
    return (f"exportable: [controller] kind = {', '.join(map(repr, ctrl))} on [reference] kind = "
            f"{', '.join(map(repr, ref))} (models {', '.join(models)})")


def export_text(component: object) -> str:
    """How an exported package words a controller or a reference: its docstring's "Exported as" paragraph.

    The paragraph ``Exported as <text>.`` of the component class's docstring gives ``<text>``; a
    class without one is worded by its docstring's summary line.

    Parameters
    ----------
    component : object
        The scenario's controller or reference (``scenario.controller``, ``scenario.reference``).
    """
    doc = inspect.getdoc(type(component)) or ""
    for para in doc.split("\n\n"):
        text = " ".join(line.strip() for line in para.splitlines())
        if text.startswith(_EXPORTED_AS):
            return text[len(_EXPORTED_AS) :].removesuffix(".")
    return doc.split("\n", 1)[0].removesuffix(".")


class ExportError(ScarapidError, RuntimeError):
    """An exported package failed to build or to pass its own check on this machine."""


@dataclass(frozen=True)
class ControllerPackage:
    """A scenario's digital controller as the files of a C99 package.

    Attributes
    ----------
    name : str
        The C prefix of every symbol (``<name>_step``, ``<name>_params``, ...).
    family : str
        The closed-loop family ``<model>_<reference>_<controller>`` of the kernel.
    precision : str
        ``"double"`` or ``"float"``.
    params : dict
        The controller's parameters in the package (name -> value, in the kernel's order).
    initial : dict
        ``q0`` (rad), ``qd0`` (rad/s) and ``xi0``: the pose the controller starts from.
    record : ndarray, shape (n, 11)
        The check's samples: t (s), measured angles (rad), scarapid's torques (N*m), and the
        scenario's reference at t: q_ref (rad), qd_ref (rad/s), qdd_ref (rad/s^2).
    files : dict
        File name -> text of every file of the package.
    measured : dict or None
        What building and checking the package on this machine gave (None if not measured).
    """

    name: str
    family: str
    precision: str
    params: dict[str, float]
    initial: dict[str, FloatArray]
    record: FloatArray = field(repr=False)
    files: dict[str, str] = field(repr=False)
    measured: JSONDict | None = None

    def writers(self) -> dict[str, _io.Writer]:
        """File name -> writer, for :func:`scarapid._io.write_outputs`."""
        return {n: _bytes_writer(text.encode()) for n, text in self.files.items()}

    def write(self, out: str | os.PathLike[str], *, force: bool = False) -> list[Path]:
        """Write the package into directory ``out``, all or nothing.

        Parameters
        ----------
        out : str or path
            The directory (created if absent).
        force : bool
            Also write into an existing non-empty directory (the package's files are replaced,
            other files kept); refused otherwise.
        """
        out = check_export_dir(out, force)
        return _io.write_outputs(out, self.writers())


def _bytes_writer(data: bytes) -> _io.Writer:
    return lambda path: path.write_bytes(data)


def check_export_dir(out: str | os.PathLike[str], force: bool, flag: str = "--out") -> Path:
    """``out`` as a directory the package may be written to, or ParameterError (nothing is created).

    Parameters
    ----------
    out : str or Path
        The directory.
    force : bool
        Accept an existing non-empty directory (it is replaced).
    flag : str
        The option's name, for the message.
    """
    p = _io.check_out_dir(out, flag)
    if p.exists() and any(p.iterdir()) and not force:
        raise ParameterError(
            f"{flag} {p} exists and is not empty; give --force to write the package into it (its files are "
            "replaced, other files kept)"
        )
    return p


def _c_name(name: str | None, scenario: Scenario) -> str:
    """The package's C name: ``name``, else the scenario's ``[export] name``, else its name made an identifier."""
    what = "name"
    if name is None and scenario.export_name:
        name, what = scenario.export_name, "[export] name"
    elif name is None:
        name = re.sub(r"\W", "_", scenario.name or "controller").strip("_") or "controller"
        name = name if name[0].isalpha() else f"c_{name}"
    if not isinstance(name, str) or not _NAME.fullmatch(name) or len(name) > 40 or name in _C_KEYWORDS:
        raise ParameterError(
            f"{what} {name!r} must be a C identifier of at most 40 characters that starts with a letter (not a "
            "C keyword), e.g. 'arm1'"
        )
    return name


def _on_demand_refusal(scenario: Scenario) -> str:
    """Why a scenario whose closed loop is compiled on demand cannot be exported."""
    why = (f"{ON_DEMAND} is set, so its closed loop is compiled on demand; unset it to export the shipped kernel"
           if forced() else f"its closed loop is compiled on demand (not shipped); {_choices()}")
    return (f"[reference] kind = {scenario.reference.kind!r} with [controller] kind = {scenario.controller.kind!r}: "
            "the C99 export packages the controller step generated ahead of time (make generate writes one per "
            f"shipped digital loop), and {why}")


def _kernel(family: str, section: str = "kernels") -> tuple[JSONDict, str]:
    """The manifest entry and the text of a shipped kernel, checked against the manifest: the family's
    (``section`` = ``"kernels"``), or a ``<model>_<controller>_ref`` kernel of ``<name>_step_ref``
    (``"ref_kernels"``)."""
    m = manifest()
    entry = m.get("export", {}).get(section, {}).get(family)
    if entry is None and section == "kernels":
        raise ParameterError(f"{family} has no exported kernel; {_choices()}")
    if entry is None:
        raise StaleBuildError(f"the manifest has no reference-input kernel {family} of the exported step_ref; "
                              "rebuild")
    res = resources.files("scarapid.export").joinpath("kernels", Path(entry["file"]).name)
    try:
        text = res.read_bytes()
    except FileNotFoundError as exc:
        raise StaleBuildError(f"scarapid/export/kernels/{Path(entry['file']).name} is missing; rebuild") from exc
    if hashlib.sha256(text).hexdigest() != m["outputs"][entry["file"]]:
        raise StaleBuildError(f"the shipped kernel {entry['file']} differs from the manifest; rebuild")
    return entry, text.decode()


#: a function definition at the start of a line of CasADi's C: its head (return type, name,
#: parameters) up to the body's opening brace
_DEFINITION = re.compile(
    r"^(?P<head>(?P<static>static\s+)?[A-Za-z_][\w \t*]*?\b(?P<name>\w+)\((?P<params>[^()]*)\))\s*\{", re.M
)


#: the lines of leading declarations of a body (``casadi_real a00, a01;``), each from its newline
_DECLARATIONS = re.compile(r"(?:\n[ \t]+(?:const\s+)?(?:casadi_real|casadi_int|int|char|float|double)\b[^;{}()=\n]*;"
                           r"[ \t]*(?=\n))*")


def _body_end(text: str, start: int) -> tuple[int, str]:
    """The index after the brace that closes the one at ``start``, and the body's code without
    its comments and string literals (for finding the identifiers it uses)."""
    depth, i, code = 0, start, []
    while i < len(text):
        c = text[i]
        if text.startswith("/*", i):
            i = text.index("*/", i) + 2
            continue
        if c in "\"'":
            j = i + 1
            while text[j] != c:
                j += 2 if text[j] == "\\" else 1
            i = j + 1
            continue
        code.append(c)
        depth += (c == "{") - (c == "}")
        i += 1
        if depth == 0:
            return i, "".join(code)
    raise RuntimeError("the kernel's C has an unbalanced brace")


def _param_names(params: str) -> list[str]:
    """The names of a C definition's parameters (``void``: none)."""
    if params.strip() in ("", "void"):
        return []
    return [re.findall(r"\w+", p)[-1] for p in params.split(",")]


#: the arguments of a kernel unit's entry point, by unit
_UNIT_ARGS = {"kernel": "&t, q_meas, m, p", "ref_kernel": "&t, q_meas, m, r, p"}


def kernel_unit(kernel: str, cname: str, precision: str, unit: str = "kernel") -> tuple[str, str]:
    """The package's ``<name>_<unit>.c`` and ``<name>_<unit>.h`` from a kernel whose prefix is ``<name>_<unit>``.

    The kernel becomes a translation unit of its own that compiles warning-free under the strict
    flags without a compiler-specific pragma: a prelude gives ``casadi_real`` the package's ``<name>_real``
    (with ``<tgmath.h>`` in float) and includes the header, and every function that does not use
    a parameter (CasADi's calling convention passes ``iw``, ``w`` and ``mem`` whether used or
    not) gets ``(void)<parameter>;`` at the end of the line of its leading declarations, else of
    its opening brace (so line numbers and C90's declarations-first rule are kept). Nothing else
    of the generated text changes. The header declares every function of external linkage the kernel
    defines, in the package's types, derived from the definitions.

    Parameters
    ----------
    kernel : str
        The shipped kernel's C with its symbol prefix renamed ``<name>_<unit>``.
    cname : str
        The package's C name.
    precision : {"double", "float"}
        The package's floating-point type.
    unit : {"kernel", "ref_kernel"}
        The kernel of ``<name>_step`` (``kernel``: arguments t, q_meas, m, p) or of
        ``<name>_step_ref`` (``ref_kernel``: t, q_meas, m, r, p).

    Returns
    -------
    source, header : str
        The texts of ``<name>_<unit>.c`` and ``<name>_<unit>.h``.
    """
    if unit not in _UNIT_ARGS:
        raise ValueError(f"unit must be one of {tuple(_UNIT_ARGS)}, got {unit!r}")
    stem = f"{cname}_{unit}"
    prefix = re.search(r"#else\s*\n\s*#define CASADI_PREFIX\(ID\) (\w+) ## ID", kernel)
    int_type = re.search(r"#ifndef casadi_int\s*\n#define casadi_int ([\w ]+?)\s*\n", kernel)
    if prefix is None or prefix.group(1) != f"{stem}_" or int_type is None:
        raise RuntimeError("the kernel's C no longer has CasADi's layout (CASADI_PREFIX, casadi_int)")
    aliases = {m.group(1): prefix.group(1) + m.group(2)
               for m in re.finditer(r"^#define (casadi_\w+) CASADI_PREFIX\((\w+)\)$", kernel, re.M)}
    types = {"casadi_real": f"{cname}_real", "casadi_int": int_type.group(1)}
    out, declarations, pos, skip = [], [], 0, 0
    for m in _DEFINITION.finditer(kernel):
        if m.start() < skip:
            continue  # inside a body already read
        brace = m.end() - 1
        skip, body = _body_end(kernel, brace)
        unused = [n for n in _param_names(m.group("params")) if not re.search(rf"\b{n}\b", body[1:])]
        decl = _DECLARATIONS.match(kernel, brace + 1)
        at = decl.end() if decl else brace + 1  # after the leading declarations: C90 has no statement before one
        out += [kernel[pos:at], "".join(f" (void){n};" for n in unused)]
        pos = at
        if not m.group("static"):
            name = m.group("name")
            head = m.group("head").replace(name, aliases.get(name, name), 1)
            declarations.append(re.sub(r"\b(casadi_real|casadi_int)\b", lambda t: types[t.group(1)], head) + ";")
    source = "".join(out) + kernel[pos:]
    tgmath = "#include <tgmath.h> /* every math function in its float version */\n" if precision == "float" else ""
    prelude = (
        f"/* {stem}.c: the generated kernel as a translation unit of its own (scarapid export). Below\n"
        f" * this prelude the text is CasADi's, its symbol prefix renamed {stem}; the only change is a\n"
        " * (void) cast of each parameter a function does not use, at the end of the line of its leading\n"
        " * declarations (else of its opening brace), so that it compiles warning-free with\n"
        " * -std=c99 -Wall -Wextra -Werror -pedantic and needs no compiler-specific pragma. */\n"
        f'#include "{stem}.h"\n'
        f"#define casadi_real {cname}_real\n"
        f"{tgmath}\n"
    )
    guard = f"{stem.upper()}_H"
    header = (
        f"/* {stem}.h: the functions of external linkage {stem}.c defines, declared from\n"
        " * their definitions by scarapid export. The controller calls only the first; the others are\n"
        f" * CasADi's helpers and metadata, every one prefixed {stem}. */\n"
        f"#ifndef {guard}\n#define {guard}\n\n"
        f'#include "{cname}_controller.h" /* {cname}_real */\n\n'
        "#ifdef __cplusplus\nextern \"C\" {\n#endif\n\n"
        f"/* arg = {{{_UNIT_ARGS[unit]}}}, res = {{tau, m_next}} (N*m, the next memory); iw, w, mem unused. */\n"
        + "\n".join(sorted(declarations, key=lambda d: not re.search(rf"\b{stem}\(", d)))
        + "\n\n#ifdef __cplusplus\n}\n#endif\n\n"
        f"#endif /* {guard} */\n"
    )
    return prelude + source, header


def _literal(v: float, precision: str) -> str:
    """A C constant equal to ``v`` in the package's precision."""
    if precision == "float":
        return np.format_float_scientific(np.float32(v), unique=True, exp_digits=2) + "f"
    text = repr(float(v))
    return text if any(c in text for c in ".e") else text + ".0"


def _round(a: ArrayLike, precision: str) -> FloatArray:
    a = np.asarray(a, dtype=float)
    return a.astype(np.float32).astype(float) if precision == "float" else a


def _initial_memory(q0: ArrayLike, qd0: ArrayLike, xi0: ArrayLike, Ts: ArrayLike, precision: str) -> FloatArray:
    """The memory ``<name>_init`` starts from, in the package's arithmetic."""
    dt: type[np.floating[Any]] = np.float32 if precision == "float" else np.float64
    q0, qd0, xi0, Ts = (np.asarray(v, dtype=dt) for v in (q0, qd0, xi0, Ts))
    z = np.zeros(2, dtype=dt)
    return np.concatenate([z, xi0, q0 - Ts * qd0, qd0, z, z]).astype(float)


def _simulated_record(sc: Scenario, entry_cl: JSONDict) -> FloatArray:
    """(t_k, measured angles, held torque) at every sample of the scenario's digital simulation."""
    pl = sc.plan
    Ts = cast(float, sc.controller.sample_time_s)  # the scenario is digital (export_controller checks)
    n = int(np.floor(sc.t_end / Ts * (1 + 1e-12)))
    t = Ts * np.arange(n + 1)
    keep = int(np.searchsorted(pl.breaks, t[-1] - 1e-9 * Ts))  # breakpoints inside (0, t_n)
    r = simulate(pl.rhs, t, pl.x0, pl.p, u=pl.u[: keep + 1], breakpoints=pl.breaks[:keep], options=pl.options,
                 jump=entry_cl["jump"])
    mem = r.x[1:, 4:16]  # the memory is constant between samples: row k+1 holds sample k's
    return np.column_stack([t[:-1], mem[:, 4:6], mem[:, 0:2]])


def _float_record(sc: Scenario, entry_cl: JSONDict, simulated: FloatArray, p32: FloatArray,
                  m0: FloatArray) -> FloatArray:
    """The simulation's times and measurements rounded to float, with the double step's torques on them."""
    step = entry_cl["step"]
    t, y = _round(simulated[:, 0], "float"), _round(simulated[:, 1:3], "float")
    m, p = m0.reshape(1, -1), p32.reshape(1, -1)
    tau = np.empty((t.size, 2))
    for k in range(t.size):
        out, m = evaluate(step, t[k : k + 1].reshape(1, 1), y[k : k + 1], m, p)
        tau[k] = out[0]
    return np.column_stack([t, y, tau])


def _toml(mapping: JSONDict) -> str:
    """``mapping`` (a resolved scenario) as TOML; checked to read back equal."""
    def value(v: object) -> str:
        if isinstance(v, bool):
            return "true" if v else "false"
        if isinstance(v, int | float):
            return repr(v)
        if isinstance(v, str):
            return json.dumps(v)
        if isinstance(v, list | tuple):
            return "[" + ", ".join(value(x) for x in v) + "]"
        raise TypeError(f"cannot write {v!r} as TOML")

    lines = [f"description = {value(mapping['description'])}"] if "description" in mapping else []
    for section, table in mapping.items():
        if section == "description":
            continue
        lines += ["", f"[{section}]"] + [f"{k} = {value(v)}" for k, v in table.items()]
    text = "\n".join(lines) + "\n"
    if tomllib.loads(text) != json.loads(json.dumps(mapping)):
        raise RuntimeError("the resolved scenario does not survive a TOML round trip")
    return text


def _fill(template: str, values: dict[str, str]) -> str:
    def sub(m: re.Match[str]) -> str:
        return values[m.group(1)]

    text = re.sub(r"@([A-Z0-9_]+)@", sub, template)
    return text


def _template(name: str) -> str:
    return resources.files("scarapid.export").joinpath("templates", name).read_text()


def _unit(unit: str) -> str:
    return "-" if unit == "1" else unit


def _fmt(v: float) -> str:
    return f"{v:.6g}"


def export_controller(scenario: Scenario, *, name: str | None = None, precision: str = "double",
                      measure: bool = True) -> ControllerPackage:
    """A scenario's digital controller as a standalone C99 package.

    Parameters
    ----------
    scenario : Scenario
        A scenario with a digital controller (``[controller] sample_time_s``).
    name : str, optional
        The C prefix of the package's symbols (default: the scenario's ``[export] name``, which the
        package's ``scenario.toml`` records, else the scenario's name, e.g. ``ngamsom_case2``).
    precision : {"double", "float"}
        The floating-point type of the package.
    measure : bool
        Build and check the package here when a C compiler is found, and put the step's measured
        cost (and, with valgrind, its instruction count) into its README (default True).

    Returns
    -------
    ControllerPackage

    Raises
    ------
    ParameterError
        For a continuous controller, a controller with nothing to export, a family without an
        exported kernel (the message names what can be exported), a closed loop compiled on demand
        (a reference or controller kind that is not shipped), a bad name or precision.
    ExportError
        If the package does not build or fails its check on this machine (``measure``).
    """
    if not isinstance(scenario, Scenario):
        raise ParameterError(f"scenario must be a scarapid.Scenario (see load_scenario), got {type(scenario).__name__}")
    if precision not in PRECISIONS:
        raise ParameterError(f"precision must be one of {tuple(PRECISIONS)}, got {precision!r}")
    if not scenario.digital:
        raise ParameterError(
            "[controller] has no sample_time_s: a continuous controller has no sampled step to export; give "
            "the sample time, e.g. --set controller.sample_time_s=0.001"
        )
    kind = scenario.controller.kind
    if kind in manifest().get("export", {}).get("not_exported", ()):
        raise ParameterError(f"[controller] kind = {kind!r} applies no control: there is nothing to export")
    if not shipped(loop_key(scenario)):
        raise ParameterError(_on_demand_refusal(scenario))
    cname = _c_name(name, scenario)
    pl = scenario.plan
    cl = closed_loop_entry(pl.rhs)
    family = cl["step"].removesuffix("_digital_step")
    entry, kernel_text = _kernel(family)
    ref_entry, ref_text = _kernel(f"{entry['model']}_{entry['controller']}_ref", "ref_kernels")
    if not set(ref_entry["params"]) <= set(entry["params"]):
        raise RuntimeError(f"the reference-input kernel {ref_entry['function']} reads parameters the family's "
                           f"kernel does not: {sorted(set(ref_entry['params']) - set(entry['params']))}")
    model = signature(pl.rhs).model
    values = dict(zip(signature(cl["step"]).params, pl.p.tolist()))
    params = {n: values[n] for n in entry["params"]}
    Ts = params["Ts"]
    q0, qd0, xi0 = pl.x0[0:2], pl.x0[2:4], pl.x0[6:8]
    if not np.array_equal(_initial_memory(q0, qd0, xi0, Ts, "double"), pl.x0[4:16]):
        raise RuntimeError("the scenario's initial controller memory no longer has the exported layout")

    simulated = _simulated_record(scenario, cl)
    tol = PRECISIONS[precision]
    if precision == "float":
        full32 = _round(pl.p, "float")
        p32 = {n: float(v) for n, v in zip(signature(cl["step"]).params, full32)}
        params = {n: p32[n] for n in entry["params"]}
        q0, qd0, xi0 = (_round(v, "float") for v in (q0, qd0, xi0))
        m0 = _initial_memory(q0, qd0, xi0, params["Ts"], "float")
        record = _float_record(scenario, cl, simulated, full32, m0)
        record = np.column_stack([record, _reference_columns(cl, record[:, 0], p32)])
    else:
        record = np.column_stack([simulated, _reference_columns(cl, simulated[:, 0], values)])
    initial = {"q0": np.array(q0), "qd0": np.array(qd0), "xi0": np.array(xi0)}

    docs = declarations(model)
    real = "float" if precision == "float" else "double"
    width = max(map(len, params))
    upper = cname.upper()
    peak = np.max(np.abs(record[:, 3:5]), axis=0)
    mm = manifest()
    angles = mm["models"][model]["angles"]
    coords = [c["name"] for c in mm["models"][model]["coordinates"]]
    sub = {
        "NAME": cname,
        "UPPER": upper,
        "GUARD": f"{upper}_CONTROLLER_H",
        "SCENARIO": scenario.name or "unnamed",
        "DESCRIPTION": scenario.description or "no description",
        "VERSION": __version__,
        "FAMILY": family,
        "CONTROLLER_DOC": export_text(scenario.controller),
        "PRECISION": real,
        "REAL": real,
        "CASADI": mm["casadi_version"],
        "DIGEST": DIGEST,
        "KERNEL_FILE": entry["file"],
        "KERNEL_FUNCTION": entry["function"],
        "KERNEL_SHA": mm["outputs"][entry["file"]],
        "N_PARAMS": str(len(params)),
        "N_MEMORY": str(len(entry["memory"])),
        "TAU_NOTE": "; the motor torque V = u / r" if kind == "drive_pid" else "; the joint torque",
        "SZ_ARG": str(entry["work"]["sz_arg"]),
        "SZ_RES": str(entry["work"]["sz_res"]),
        "TOL": f"{tol:.0e}",
        "TOL_TEXT": f"{tol:.0e}",
    }
    kernel_c, kernel_h = kernel_unit(kernel_text.replace(entry["function"], f"{cname}_kernel"), cname, precision)
    iw_type = re.search(rf"\bint {cname}_kernel\(.*?, (\w+)\* iw,", kernel_h)
    if iw_type is None:
        raise RuntimeError("the kernel's entry point no longer has CasADi's calling convention")
    iw, w = entry["work"]["sz_iw"], entry["work"]["sz_w"]
    decl = (f"  {iw_type.group(1)} iw[{iw}];\n" if iw else "") + (f"  {cname}_real w[{w}];\n" if w else "")
    sub["WORK_DECL"] = decl
    sub["WORK_ARGS"] = f"{'iw' if iw else '0'}, {'w' if w else '0'}"
    sub["PARAM_FIELDS"] = "\n".join(
        f"  {cname}_real {n};{' ' * (width - len(n))}  /* {_unit(docs[n]['unit'])}: {docs[n]['doc']} */" for n in params
    )
    sub["PARAM_VALUES"] = "\n".join(f"  {_literal(v, precision)},  /* {n} */" for n, v in params.items())
    sub["PARAM_COPY"] = "\n".join(f"  p[{i}] = prm->{n};" for i, n in enumerate(params))
    ref_c, ref_h = kernel_unit(ref_text.replace(ref_entry["function"], f"{cname}_ref_kernel"), cname, precision,
                               "ref_kernel")
    ref_iw, ref_w = ref_entry["work"]["sz_iw"], ref_entry["work"]["sz_w"]
    sub.update({
        "REF_KERNEL_FILE": ref_entry["file"],
        "REF_KERNEL_FUNCTION": ref_entry["function"],
        "REF_KERNEL_SHA": mm["outputs"][ref_entry["file"]],
        "REF_N_PARAMS": str(len(ref_entry["params"])),
        "REF_SZ_ARG": str(ref_entry["work"]["sz_arg"]),
        "REF_SZ_RES": str(ref_entry["work"]["sz_res"]),
        "REF_WORK_DECL": (f"  {iw_type.group(1)} iw[{ref_iw}];\n" if ref_iw else "")
                         + (f"  {cname}_real w[{ref_w}];\n" if ref_w else ""),
        "REF_WORK_ARGS": f"{'iw' if ref_iw else '0'}, {'w' if ref_w else '0'}",
        "REF_PARAM_COPY": "\n".join(f"  p[{i}] = prm->{n};" for i, n in enumerate(ref_entry["params"])),
    })
    qdd_note = ("This controller reads qdd_ref but does not use it (only the model-based laws do)."
                if not {"qdd_ref1", "qdd_ref2"} & set(ref_entry["reference_input_used"]) else "")
    sub["QDD_NOTE"] = f" {qdd_note}" if qdd_note else ""
    sub["QDD_NOTE_C"] = f"\n * {qdd_note}" if qdd_note else ""
    for key, v in (("Q0", q0), ("QD0", qd0), ("XI0", xi0)):
        sub[key] = ", ".join(_literal(x, precision) for x in v)

    files = {
        f"{cname}_controller.h": _fill(_template("controller.h.in"), sub),
        f"{cname}_controller.c": _fill(_template("controller.c.in"), sub),
        f"{cname}_kernel.h": kernel_h,
        f"{cname}_kernel.c": kernel_c,
        f"{cname}_ref_kernel.h": ref_h,
        f"{cname}_ref_kernel.c": ref_c,
        "check.c": _fill(_template("check.c.in"), sub),
        "Makefile": _fill(_template("Makefile.in"), sub),
        "CMakeLists.txt": _fill(_template("CMakeLists.txt.in"), sub),
        f"{cname}_record.txt": _record_text(record, scenario, precision),
        "scenario.toml": _toml({**scenario.to_mapping(), "export": {"name": cname}}),  # re-exported as cname
    }
    measured = _measure(files, cname, precision) if measure else None

    readme = dict(sub)
    readme.update({
        "FAMILY_TEXT": f"{export_text(scenario.controller)} on {export_text(scenario.reference)} (family `{family}`)",
        "TS_TEXT": f"{_fmt(Ts * 1e3)} ms",
        "MATH_NOTE": " (the float package includes `<tgmath.h>`, C99's type-generic macros over `<math.h>`, so "
                     "that every math call is its float version)" if precision == "float" else "",
        "WORK_TEXT": "the arrays of pointers to its arguments and results" if not (iw or w)
                     else f"{iw} integers and {w} reals",
        "ANGLES": f"the model `{model}`'s {angles} angles ({', '.join(coords)})",
        "TAU_TEXT": "the motor torque V = u / r per joint (the drive-level PID's output)" if kind == "drive_pid"
                    else "the joint torque per joint",
        "PARAM_TABLE": "\n".join(f"| `{n}` | {_fmt(v)} | {_unit(docs[n]['unit'])} | {docs[n]['doc']} |"
                                 for n, v in params.items())
                       + "\n" + "\n".join(f"| `{k}` | {', '.join(_fmt(x) for x in initial[k])} | {u} | {d} |"
                                          for k, u, d in (("q0", "rad", "angles at the first sample"),
                                                          ("qd0", "rad/s", "joint rates at the first sample"),
                                                          ("xi0", "rad*s", "integral state at the first sample"))),
        "N_SAMPLES": str(record.shape[0]),
        "RECORD_TEXT": _record_source(precision, sc_t=record[-1, 0]),
        "PEAK_TEXT": ", ".join(f"{_fmt(v)} N·m" for v in peak),
        "FLOAT_NOTE": "" if precision == "double" else (
            " In single precision the torques cannot match to 1e-5: a float resolves an angle of 1 rad to "
            "6e-8 rad, and the torque is a gain times the difference of such angles; the record therefore "
            "holds float-representable times and angles (both sides see the same measurements), and the "
            "tolerance is 1e-4 of the peak."),
        "MEASURED": _measured_text(measured, cname),
    })
    files["README.md"] = _fill(_template("README.md.in"), readme)
    return ControllerPackage(cname, family, precision, params, initial, record, files, measured)


def _record_source(precision: str, sc_t: float) -> str:
    if precision == "double":
        return (f"t = 0 to {_fmt(sc_t)} s: the measured angles and held torques of scarapid's digital simulation "
                "of the scenario, sample by sample, and the scenario's reference at each sample")
    return (f"t = 0 to {_fmt(sc_t)} s: the times and measured angles of scarapid's digital simulation rounded to "
            "float, the torques scarapid's compiled double-precision step gives on them from the "
            "float-rounded parameters and initial memory, and the scenario's reference at those times from "
            "the float-rounded parameters")


def _reference_columns(entry_cl: JSONDict, t: FloatArray, values: dict[str, float]) -> FloatArray:
    """(q_ref, qd_ref, qdd_ref) at the times ``t`` (rad, rad/s, rad/s^2): the scenario's reference
    function, compiled, on the parameter values by name (the step's ``values``)."""
    fn = entry_cl["reference_function"]
    sig = signature(fn)
    p = np.array([[values[n] for n in sig.params]])
    out = dict(zip((n for n, _ in sig.outputs), evaluate(fn, np.asarray(t, dtype=float).reshape(-1, 1), p),
                   strict=True))
    return np.column_stack([out["q_d"], out["q_d_dot"], out["q_d_ddot"]])


def _record_text(record: FloatArray, scenario: Scenario, precision: str) -> str:
    head = [
        f"# scarapid export of scenario '{scenario.name or 'unnamed'}' ({precision}); manifest digest {DIGEST}",
        "# one row per sample k: t_s q1_rad q2_rad tau1_Nm tau2_Nm (the torque held from sample k), then the",
        "# scenario's reference at t_k: q_ref1_rad q_ref2_rad qd_ref1_rad_s qd_ref2_rad_s qdd_ref1_rad_s2 "
        "qdd_ref2_rad_s2",
    ]
    rows = [" ".join(repr(float(v)) for v in row) for row in record]
    return "\n".join(head + rows) + "\n"


def _compiler() -> list[str] | None:
    cc = os.environ.get("CC")
    if cc:
        return cc.split()
    for c in ("cc", "gcc", "clang"):
        if shutil.which(c):
            return [c]
    return None


def _env() -> dict[str, str]:
    """The environment of the compiler and the check: the interpreter's, without a preloaded runtime
    (a sanitizer build of scarapid runs under one; the compiler and the check program must not)."""
    return {k: v for k, v in os.environ.items() if k not in ("LD_PRELOAD", "ASAN_OPTIONS", "UBSAN_OPTIONS")}


def _run(cmd: list[str], cwd: Path, what: str, timeout: float) -> str:
    try:
        proc = subprocess.run(cmd, cwd=cwd, capture_output=True, text=True, timeout=timeout, env=_env())
    except (OSError, subprocess.TimeoutExpired) as exc:
        raise ExportError(f"{what}: {exc}") from None
    if proc.returncode != 0:
        raise ExportError(f"{what} failed (exit {proc.returncode}): {(proc.stdout + proc.stderr).strip()[-2000:]}")
    return proc.stdout


#: the check's line of ``<name>_step_ref`` per joint: its largest difference relative to the peak
_REF_REL = r"_step_ref on the recorded reference: max \|tau - tau_scarapid\| = \S+ N\*m \((\S+) relative to the peak"
STRICT_FLAGS = ("-std=c99", "-Wall", "-Wextra", "-Werror", "-pedantic", "-O2")


def _measure(files: dict[str, str], name: str, precision: str) -> JSONDict | None:
    """Build the package with the strict flags, run its check and time it; None without a compiler.

    Every ``.c`` is compiled on its own, as a build of the package's directory compiles it (the
    check with its ``<NAME>_CHECK_MAIN``), and the objects are linked into the check program.
    """
    cc = _compiler()
    if cc is None:
        return None
    with tempfile.TemporaryDirectory(prefix="scarapid-export-") as tmp:
        d = Path(tmp)
        for n, text in files.items():
            (d / n).write_bytes(text.encode())
        exe = f"./{name}_check"
        objects = []
        for src in sorted(n for n in files if n.endswith(".c")):
            obj = src.removesuffix(".c") + ".o"
            main = [f"-D{name.upper()}_CHECK_MAIN"] if src == "check.c" else []
            _run([*cc, *STRICT_FLAGS, *main, "-c", src, "-o", obj], d, f"building {name} with {' '.join(cc)}", 300)
            objects.append(obj)
        _run([*cc, *objects, "-lm", "-o", exe], d, f"linking {name} with {' '.join(cc)}", 300)
        try:
            out = _run([exe, f"{name}_record.txt"], d, f"{name}_check", 600)
        except ExportError as exc:
            found = [float(x) for x in re.findall(r"= (\S+) of the peak", str(exc))]
            found_ref = [float(x) for x in re.findall(_REF_REL, str(exc))]
            if precision != "float" or len(found) != 2 or len(found_ref) != 2:
                raise
            raise ExportError(
                f"--float: the single-precision controller's torques differ from scarapid's by up to "
                f"{max(found + found_ref):.2g} of the peak torque on this scenario, beyond the check's "
                f"{FLOAT_TOLERANCE:.0e} (its gains amplify float rounding); export it in double precision"
            ) from None
        rel = [float(x) for x in re.findall(r"= (\S+) of the peak", out)]
        rel_ref = [float(x) for x in re.findall(_REF_REL, out)]
        between = re.search(r"_step_ref - \w+_step: max \|difference\| = (\S+), (\S+) N\*m", out)
        cost = re.search(r"median (\S+) ns per call \(min (\S+) ns; (\d+) repeats of (\d+) calls", out)
        cost_ref = re.search(r"step_ref cost: median (\S+) ns per call \(min (\S+) ns", out)
        if len(rel) != 2 or len(rel_ref) != 2 or between is None or cost is None or cost_ref is None:
            raise ExportError(f"{name}_check printed an unexpected report: {out[-2000:]}")
        version = _run([*cc, "--version"], d, "the compiler's version", 60).splitlines()
        measured: JSONDict = {
            "compiler": version[0] if version else " ".join(cc),
            "flags": " ".join(STRICT_FLAGS),
            "machine": _machine(),
            "max_rel_diff": rel,
            "max_rel_diff_ref": rel_ref,
            "step_ref_minus_step_Nm": [float(between.group(1)), float(between.group(2))],
            "step_ns_median": float(cost.group(1)),
            "step_ns_min": float(cost.group(2)),
            "step_ref_ns_median": float(cost_ref.group(1)),
            "step_ref_ns_min": float(cost_ref.group(2)),
            "repeats": int(cost.group(3)),
            "calls_per_repeat": int(cost.group(4)),
            "instructions_per_step": None,
            "instructions_per_step_ref": None,
        }
        if shutil.which("valgrind"):
            n_steps = sum(1 for line in files[f"{name}_record.txt"].splitlines() if not line.startswith("#"))
            for fn, key in ((f"{name}_step", "instructions_per_step"),
                            (f"{name}_step_ref", "instructions_per_step_ref")):
                _run(["valgrind", "-q", "--tool=callgrind", "--callgrind-out-file=callgrind.out",
                      f"--toggle-collect={fn}", exe, "--no-timing", f"{name}_record.txt"], d, "valgrind", 600)
                m = re.search(r"^(?:summary|totals): (\d+)", (d / "callgrind.out").read_text(), re.M)
                if m:
                    measured[key] = int(m.group(1)) / n_steps
        return measured


def _machine() -> str:
    model = ""
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                model = line.split(":", 1)[1].strip()
                break
    except OSError:
        pass
    return f"{platform.system()} {platform.machine()}" + (f", {model}" if model else "") + f", {os.cpu_count()} cores"


def _measured_text(measured: JSONDict | None, name: str) -> str:
    if measured is None:
        return (f"Not measured (no C compiler was found at export, or it was skipped). `make check` prints "
                f"`{name}_step`'s cost per call and `make instructions` its instruction count.")
    rel = ", ".join(f"{r:.2g}" for r in measured["max_rel_diff"])
    rel_ref = ", ".join(f"{r:.2g}" for r in measured["max_rel_diff_ref"])
    between = ", ".join(f"{r:.2g}" for r in measured["step_ref_minus_step_Nm"])
    lines = [
        f"On {measured['machine']}, {measured['compiler']}, `{measured['flags']}`:",
        "",
        f"- `check` passed: the largest torque difference from scarapid's is {rel} of the peak (joints 1, 2); "
        f"`{name}_step_ref` fed the recorded reference: {rel_ref} of the peak, and it differs from "
        f"`{name}_step` by at most {between} N·m.",
        f"- `{name}_step` costs **{measured['step_ns_median']:.0f} ns** per call (median of {measured['repeats']} "
        f"repeats of {measured['calls_per_repeat']} calls, processor time; fastest repeat "
        f"{measured['step_ns_min']:.0f} ns); `{name}_step_ref` {measured['step_ref_ns_median']:.0f} ns "
        f"(fastest {measured['step_ref_ns_min']:.0f} ns).",
    ]
    if measured["instructions_per_step"] is not None:
        lines.append(f"- {measured['instructions_per_step']:.0f} instructions per call (valgrind's callgrind, "
                     "the step and everything it calls)"
                     + (f"; `{name}_step_ref` {measured['instructions_per_step_ref']:.0f}."
                        if measured["instructions_per_step_ref"] is not None else "."))
    lines += ["", "`make check` measures the cost again on the machine it runs on."]
    return "\n".join(lines)
