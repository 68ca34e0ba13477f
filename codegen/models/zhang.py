"""Zhang's Adept 550 (SPEC §4): the arm in absolute angles beta, uniform rods.

Presets: ``physical`` (I = m L^2/12, no gravity; the default) and ``paper``
(the paper's 7/12 coefficient, i.e. I = m L^2/3, and in-plane gravity 9.81).
Link lengths are Adept's public data; masses are assumptions (SPEC §4).
"""

from __future__ import annotations

from codegen.models import arm
from codegen.models.spec import ModelSpec

L1, L2 = 0.300, 0.250
M1, M2, M3 = 10.0, 5.0, 2.0  # assumed: the paper prints no masses


def _preset(rod_factor: float, g: float) -> dict[str, float]:
    return {
        "L1": L1, "L2": L2, "Lc1": L1 / 2, "Lc2": L2 / 2, "m1": M1, "m2": M2,
        "I1": rod_factor * M1 * L1**2, "I2": rod_factor * M2 * L2**2,
        "m_p": M3, "I_p": 0.0, "C1": 0.0, "C2": 0.0, "g_plane": g,
    }


def build():
    return arm.arm_functions("zhang", arm.TwoLinkArm("absolute"), with_jv=True)


MODEL = ModelSpec(
    name="zhang",
    doc="Adept 550 two-link arm, absolute link angles beta (Zhang 2010)",
    source=__file__,
    coordinates=(("beta1", "rad"), ("beta2", "rad")),
    params=arm.PARAMS,
    presets={"physical": _preset(1.0 / 12.0, 0.0), "paper": _preset(1.0 / 3.0, 9.81)},
    build=build,
)
