"""Pure derivation step: model -> ordered {name: GenFunction}, with contract checks."""

from __future__ import annotations

import casadi as ca

from .models.spec import GenFunction, ModelSpec

#: options of every emitted casadi.Function (recorded in the manifest)
FUNCTION_OPTIONS = {"cse": True}
#: casadi.CodeGenerator options of every generated C file (recorded in the manifest)
CODEGEN_OPTIONS = {
    "casadi_int": "int",
    "casadi_real": "double",
    "cpp": False,
    "indent": 2,
    "main": False,
    "mex": False,
    "verbose": False,
    "with_header": True,
    "with_mem": False,
}


class DerivationError(RuntimeError):
    """A derived function would break the generated-code contract."""


def check(model: ModelSpec, g: GenFunction) -> GenFunction:
    """``g`` checked against the generated-code contract, its outputs densified."""
    f = g.function
    name = f.name()
    if not name.startswith(model.name + "_"):
        raise DerivationError(f"{name}: C names must start with '{model.name}_'")
    if f.has_free():
        raise DerivationError(f"{name}: free symbols {f.get_free()} are not arguments")
    names_in = f.name_in()
    if names_in[-1] != "p":
        raise DerivationError(f"{name}: the parameter vector 'p' must be the last input")
    if "t" in names_in and names_in.index("t") != 0:
        raise DerivationError(f"{name}: time 't' must be the first input")
    if f.nnz_in(names_in.index("p")) != len(g.params):
        raise DerivationError(f"{name}: p has {f.nnz_in('p')} entries but {len(g.params)} names")
    for i in range(f.n_in()):
        if not f.sparsity_in(i).is_dense() or f.size2_in(i) != 1:
            raise DerivationError(f"{name}: input {names_in[i]} must be a dense column")
    # Outputs are densified so that the compiled side can treat every buffer
    # as a dense column-major array of rows*cols doubles.
    ins = f.sx_in()
    outs = [ca.densify(o) for o in f.call(ins)]
    dense = ca.Function(name, ins, outs, names_in, f.name_out(), dict(FUNCTION_OPTIONS))
    return GenFunction(dense, g.params, g.doc, g.meta, g.domain)


def derive(model: ModelSpec) -> dict[str, GenFunction]:
    """Build and check every function of ``model``, in declaration order."""
    out: dict[str, GenFunction] = {}
    for g in model.build():
        g = check(model, g)
        name = g.function.name()
        if name in out:
            raise DerivationError(f"{name} is defined twice")
        out[name] = g
    return out
