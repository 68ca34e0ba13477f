"""Symbolic side of scarapid: model definitions, CasADi derivations, C emission.

Never imported at runtime by the installed package. Run ``python -m codegen``
to (re)write ``generated/`` and ``python -m codegen --check`` to verify it.
"""
