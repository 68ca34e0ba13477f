"""Lane kernels: every generated function again, as a C++ template over the number type.

CasADi's C evaluates one point per call. For SIMD across points the same
instruction sequence (``Function.instruction_*`` of the SX algorithm) is
written once more as ``template <class R> void name(const R* const* arg,
R* const* res)``; the compiled core instantiates it with ``double`` (one
point) and with vectors of 2, 4 or 8 doubles (one point per lane), chosen at
run time by CPU. Every instantiation performs the same IEEE operations in
the same order, so a point gives the same bits in every lane and alone.

For each right-hand side ``<m>_..._rhs(t, x, [u], p)`` a companion
``<rhs>_stiff`` returns (f, df/dx, df/dt), derived here by CasADi, for the
Rosenbrock solver. The files are recorded in MANIFEST.json like every output.
"""

from __future__ import annotations

import casadi as ca

from .derive import FUNCTION_OPTIONS

#: bump when the emitted form changes (recorded in the manifest)
VERSION = 1
TABLE = "scarapid_lanes.inc"
COMPANION = "_stiff"

_BINARY = {ca.OP_ADD: "+", ca.OP_SUB: "-", ca.OP_MUL: "*", ca.OP_DIV: "/"}
_CALL1 = {
    ca.OP_SIN: "sin",
    ca.OP_COS: "cos",
    ca.OP_SQRT: "sqrt",
    ca.OP_ACOS: "acos",
    ca.OP_NOT: "lnot",
    ca.OP_FABS: "fabs",
    ca.OP_SIGN: "sign",
    ca.OP_EXP: "exp",
    ca.OP_TANH: "tanh",
    ca.OP_FLOOR: "floor",
}
_CALL2 = {
    ca.OP_ATAN2: "atan2",
    ca.OP_LT: "lt",
    ca.OP_LE: "le",
    ca.OP_EQ: "eq",
    ca.OP_NE: "ne",
    ca.OP_AND: "land",
    ca.OP_FMIN: "fmin",
    ca.OP_FMAX: "fmax",
    ca.OP_IF_ELSE_ZERO: "if_else_zero",
}


def _const(v: float) -> str:
    text = float(v).hex()
    if "inf" in text or "nan" in text:
        raise ValueError(f"non-finite constant {v} in a generated function")
    return f"R({text})"


def _body(f: ca.Function) -> list[str]:
    lines = [f"  R {', '.join(f'a{i}' for i in range(f.sz_w()))};"] if f.sz_w() else []
    for k in range(f.n_instructions()):
        op, ins, outs = f.instruction_id(k), f.instruction_input(k), f.instruction_output(k)
        if op == ca.OP_INPUT:
            lines.append(f"  a{outs[0]} = arg[{ins[0]}][{ins[1]}];")
        elif op == ca.OP_OUTPUT:
            lines.append(f"  res[{outs[0]}][{outs[1]}] = a{ins[0]};")
        elif op == ca.OP_CONST:
            lines.append(f"  a{outs[0]} = {_const(f.instruction_constant(k))};")
        elif op in _BINARY:
            lines.append(f"  a{outs[0]} = a{ins[0]} {_BINARY[op]} a{ins[1]};")
        elif op == ca.OP_ASSIGN:
            lines.append(f"  a{outs[0]} = a{ins[0]};")
        elif op == ca.OP_NEG:
            lines.append(f"  a{outs[0]} = -a{ins[0]};")
        elif op == ca.OP_SQ:
            lines.append(f"  a{outs[0]} = a{ins[0]} * a{ins[0]};")
        elif op == ca.OP_TWICE:
            lines.append(f"  a{outs[0]} = a{ins[0]} + a{ins[0]};")
        elif op == ca.OP_INV:
            lines.append(f"  a{outs[0]} = R(1.0) / a{ins[0]};")
        elif op in _CALL1:
            lines.append(f"  a{outs[0]} = L::{_CALL1[op]}(a{ins[0]});")
        elif op in _CALL2:
            lines.append(f"  a{outs[0]} = L::{_CALL2[op]}(a{ins[0]}, a{ins[1]});")
        else:
            raise NotImplementedError(f"{f.name()}: SX operation {op} has no lane form; add it to codegen/lanes.py")
    return lines


def is_rhs(f: ca.Function) -> bool:
    """True for a right-hand side f(t, x, [u], p) -> xdot."""
    names = f.name_in()
    return (
        f.name().endswith("_rhs")
        and names[:2] == ["t", "x"]
        and names[-1] == "p"
        and len(names) in (3, 4)
        and f.nnz_out(0) == f.nnz_in(1)
    )


def companion(f: ca.Function) -> ca.Function:
    """(f, df/dx, df/dt) of a right-hand side, for the Rosenbrock solver (columns dense, column-major)."""
    ins = f.sx_in()
    xdot = f.call(ins)[0]
    jx = ca.densify(ca.jacobian(xdot, ins[1]))
    jt = ca.densify(ca.jacobian(xdot, ins[0]))
    return ca.Function(
        f.name() + COMPANION, ins, [ca.densify(xdot), jx, jt], f.name_in(), ["f", "f_x", "f_t"],
        dict(FUNCTION_OPTIONS),
    )


def _shape(f: ca.Function, inputs: bool) -> str:
    n = f.n_in() if inputs else f.n_out()
    nnz = f.nnz_in if inputs else f.nnz_out
    return ", ".join(str(nnz(i)) for i in range(n))


def render(derived: dict[str, dict]) -> dict[str, str]:
    """{file name: text}: one ``<model>_lanes.hpp`` per model and the table ``scarapid_lanes.inc``."""
    files: dict[str, str] = {}
    table = [
        "/* Every lane kernel, written by `python -m codegen` (codegen/lanes.py). Do not edit.",
        " * SCARAPID_LANE(name, n_in, n_out, (nnz of each input), (nnz of each output)) for every kernel,",
        " * SCARAPID_STIFF(rhs) for every right-hand side with a companion rhs_stiff. */",
    ]
    stiff = []
    for model, functions in derived.items():
        out = [
            f"// Lane kernels of model {model}, written by `python -m codegen` (codegen/lanes.py). Do not edit.",
            "#pragma once",
            '#include "lanes.hpp"',
            "namespace scarapid::lanes {",
        ]
        fns = []
        for g in functions.values():
            f = g.function
            fns.append(f)
            if is_rhs(f):
                fns.append(companion(f))
                stiff.append(f"SCARAPID_STIFF({f.name()})")
        for f in fns:
            out.append(f"// {f}")
            out.append("template <class R>")
            out.append(f"inline void {f.name()}(const R* const* arg, R* const* res) {{")
            out += _body(f)
            out.append("}")
            shapes = f"({_shape(f, True)}), ({_shape(f, False)})"
            table.append(f"SCARAPID_LANE({f.name()}, {f.n_in()}, {f.n_out()}, {shapes})")
        out.append("}  // namespace scarapid::lanes")
        files[f"{model}_lanes.hpp"] = "\n".join(out) + "\n"
    files[TABLE] = "\n".join(table + stiff) + "\n"
    return files


def manifest_entry() -> dict:
    """What the manifest records about the lane kernels."""
    return {
        "version": VERSION,
        "companion_suffix": COMPANION,
        "doc": "C++ templates of every function over the number type (double or a SIMD vector); "
        "<rhs>_stiff = (f, df/dx, df/dt)",
    }
