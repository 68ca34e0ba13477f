"""Your own control laws: :func:`custom` registers a Python function of CasADi symbols as a controller.

A scenario runs it with ``[controller] kind = "custom"``, ``law = "<name>"`` (see
:mod:`scarapid.scenario.custom` for what the law receives and how it is compiled)::

    import scarapid

    def pd_gravity(s):  # PD plus the internal model's gravity, per joint
        kp, kd = s.params["kp"], s.params["kd"]
        return kp * (s.q_ref - s.q) + kd * (s.qd_ref - s.qd) + s.g(s.q)

    scarapid.controllers.custom("pd_gravity", pd_gravity, params={"kp": 400.0, "kd": 40.0})
"""

from __future__ import annotations

from scarapid.scenario.custom import CustomLaw, LawSymbols, custom

__all__ = ["CustomLaw", "LawSymbols", "custom"]
