"""Instruction tapes of selected generated functions, for interval evaluation at run time.

The run time must not need CasADi, so the SX algorithm of a function is walked
here, at generation time, and written as plain JSON: one row per instruction
``[op, dst, a, b]`` with our own op codes (``OPCODES``), work-vector indices and
an index into ``constants``. The value tape walks exactly the function that is
compiled into the extension, so an interval evaluation follows the same
sequence of operations as the generated C. An operation without an interval
rule stops generation.

Row layout: ``input``: dst = work slot, a = input index, b = nonzero index;
``output``: dst = output index, a = nonzero index, b = work slot; ``const``:
a = index into ``constants``; unary ops: a = operand; binary ops: a, b.
"""

from __future__ import annotations

import json
import re

import casadi as ca

TAPES_FILE = "ngamsom_tapes.json"
SCHEMA = 1

#: model -> names of its functions to tape
TAPED = {"ngamsom": ("ngamsom_error_lin",)}

#: our op codes (stable, independent of CasADi's numbering)
OPCODES = {
    "input": 0,
    "output": 1,
    "const": 2,
    "add": 3,
    "sub": 4,
    "mul": 5,
    "div": 6,
    "neg": 7,
    "twice": 8,
    "sq": 9,
    "inv": 10,
    "sin": 11,
    "cos": 12,
}
_FROM_CASADI = {getattr(ca, "OP_" + name.upper()): name for name in OPCODES}
_BINARY = {"add", "sub", "mul", "div"}


class TapeError(RuntimeError):
    """A function uses an operation the interval evaluator has no rule for."""


def walk(f: ca.Function) -> dict:
    """The instruction tape of an SX function as a JSON-ready dict."""
    if not f.is_a("SXFunction"):
        raise TapeError(f"{f.name()}: only SX functions can be taped")
    rows, consts = [], []
    for k in range(f.n_instructions()):
        name = _FROM_CASADI.get(f.instruction_id(k))
        if name is None:
            raise TapeError(f"{f.name()}: instruction {k} (CasADi op {f.instruction_id(k)}) has no interval rule")
        ins, outs = f.instruction_input(k), f.instruction_output(k)
        if name == "input":
            row = [outs[0], ins[0], ins[1]]
        elif name == "output":
            row = [outs[0], outs[1], ins[0]]
        elif name == "const":
            consts.append(float(f.instruction_constant(k)))
            row = [outs[0], len(consts) - 1, -1]
        elif name in _BINARY:
            row = [outs[0], ins[0], ins[1]]
        else:
            row = [outs[0], ins[0], -1]
        rows.append([OPCODES[name], *row])
    return {
        "inputs": [{"name": n, "nnz": f.nnz_in(i)} for i, n in enumerate(f.name_in())],
        "outputs": [{"name": n, "shape": list(f.size_out(i))} for i, n in enumerate(f.name_out())],
        "n_work": f.sz_w(),
        "constants": consts,
        "tape": rows,
    }


def render(derived: dict[str, dict]) -> dict[str, str]:
    """{TAPES_FILE: text} with the ``TAPED`` functions of the models in ``derived`` ({} if none)."""
    functions = {}
    for model, names in TAPED.items():
        for name in names if model in derived else ():
            if name not in derived[model]:
                raise TapeError(f"model {model} no longer derives {name}, which is taped")
            g = derived[model][name]
            functions[name] = {"params": list(g.params), **walk(g.function)}
    if not functions:
        return {}
    doc = {
        "schema": SCHEMA,
        "casadi_version": ca.__version__,
        "opcodes": OPCODES,
        "row_layout": "[op, dst, a, b]; see codegen/tapes.py",
        "functions": functions,
    }
    return {TAPES_FILE: _dumps(doc)}


def _dumps(doc: dict) -> str:
    """Sorted-key JSON, one tape row a line (readable diffs), LF endings."""
    rows: list[list[int]] = []

    def mark(obj):
        if isinstance(obj, dict):
            return {k: mark(v) for k, v in obj.items()}
        if isinstance(obj, list) and obj and isinstance(obj[0], list):
            rows.extend(obj)
            return [f"@row{len(rows) - len(obj) + i}@" for i in range(len(obj))]
        return obj

    text = json.dumps(mark(doc), sort_keys=True, indent=1)
    return re.sub(r'"@row(\d+)@"', lambda m: json.dumps(rows[int(m.group(1))], separators=(",", ":")), text) + "\n"
