"""Ngamsom's load-varying SCARA (SPEC §5): the arm in relative joint angles q.

L2 is not printed in the paper; 0.30 m reproduces its matrices. The payload
defaults to zero; the Python layer sets I_p = c_p m_p (c_p = 0.005 m^2) when
only m_p is given.
"""

from __future__ import annotations

from codegen.models import arm
from codegen.models.spec import ModelSpec

CP = 0.005  # m^2, payload shape factor I_p = CP * m_p


def build():
    return arm.arm_functions("ngamsom", arm.TwoLinkArm("relative"))


MODEL = ModelSpec(
    name="ngamsom",
    doc="load-varying SCARA, relative joint angles q (Ngamsom)",
    source=__file__,
    coordinates=(("q1", "rad"), ("q2", "rad")),
    params=arm.PARAMS,
    presets={
        "default": {
            "L1": 0.3, "L2": 0.30, "Lc1": 0.178, "Lc2": 0.2, "m1": 2.61, "m2": 3.45,
            "I1": 0.198, "I2": 0.184, "m_p": 0.0, "I_p": 0.0, "C1": 0.0, "C2": 0.0,
            "g_plane": 0.0,
        }
    },
    build=build,
)
