"""The two paper arms as chains: two continuous joints about z in the horizontal plane.

Both take the parameter mapping of :func:`scarapid.model` (``L1, L2, Lc1, Lc2, m1, m2, I1, I2,
C1, C2, g_plane``; ``m_p``, ``I_p`` are the payload, not the chain). I_i is the centroidal moment
about the joint axis (the scalar inertia form), the tool is the tip of link 2 and in-plane gravity
g_plane acts along -y. Zhang's chain records ``angles = "absolute"``: its q are the link angles
beta = S q_rel, and its damping acts on them, as in the model.
"""

from __future__ import annotations

from collections.abc import Mapping

from scarapid.arms.chain import Chain, Inertial, Joint


def _two_link(p: Mapping[str, float], angles: str, name: str) -> Chain:
    joints = tuple(
        Joint(
            f"joint{i}",
            "continuous",
            f"link{i}",
            origin_xyz_m=(0.0 if i == 1 else float(p["L1"]), 0.0, 0.0),
            axis=(0.0, 0.0, 1.0),
            inertial=Inertial(float(p[f"m{i}"]), (float(p[f"Lc{i}"]), 0.0, 0.0), float(p[f"I{i}"])),
            damping=float(p[f"C{i}"]),
        )
        for i in (1, 2)
    )
    return Chain(joints, name, tool_xyz_m=(float(p["L2"]), 0.0, 0.0),
                 gravity_m_s2=(0.0, -float(p["g_plane"]) or 0.0, 0.0), angles=angles)


def zhang_chain(params: Mapping[str, float]) -> Chain:
    """Zhang's Adept 550 as a chain in absolute link angles (``scarapid.model("zhang").params``)."""
    return _two_link(params, "absolute", "zhang")


def ngamsom_chain(params: Mapping[str, float]) -> Chain:
    """Ngamsom's SCARA as a chain in relative joint angles (``scarapid.model("ngamsom").params``)."""
    return _two_link(params, "relative", "ngamsom")
