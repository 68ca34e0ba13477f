"""Symbolic side of scarapid: model definitions, CasADi derivations, C emission.

Run ``python -m codegen`` to (re)write ``generated/`` and ``python -m codegen --check`` to verify it.
The wheel ships this package as ``scarapid._codegen`` (its imports are relative), for the families
that ``scarapid._runtime`` derives and compiles at first use; it needs CasADi (the ``codegen`` extra).
"""
