"""The numbers of a chain description, without CasADi: what goes into ``p``, and what does not.

Input: the plain dict of ``scarapid.arms.Chain.to_dict()``. :func:`parameters` lists every number
of the description in the order of ``p`` (then the payload ``m_p``, ``I_p``), :func:`values` is that
``p``; :func:`structure` is what the derived functions depend on besides ``p``, and
:func:`template` is the description with every number of ``p`` replaced by a placeholder: the
functions derived from it are those derived from the description itself, so a compiled module of
the template serves every description of its structure (``scarapid.load_arm`` keys its build by it).

This module imports only NumPy and the standard library, and nothing of its package: the
``scarapid`` side loads it by its file path to compute templates and values where CasADi is not
installed.
"""

from __future__ import annotations

import hashlib
import json
from dataclasses import dataclass

import numpy as np

MOVING = ("revolute", "prismatic", "continuous")
XYZ = ("x", "y", "z")
RPY = ("roll", "pitch", "yaw")
TENSOR = (("xx", 0, 0), ("xy", 0, 1), ("xz", 0, 2), ("yy", 1, 1), ("yz", 1, 2), ("zz", 2, 2))


@dataclass(frozen=True)
class Entry:
    """One entry of ``p``: its name, value, SI unit, meaning and domain."""

    name: str
    value: float
    unit: str
    doc: str
    domain: str = "real"


def _units(kind: str) -> tuple[str, str, str]:
    """(position, force, velocity) units of a joint coordinate."""
    return ("m", "N", "m/s") if kind == "prismatic" else ("rad", "N*m", "rad/s")


def parameters(d: dict) -> list[Entry]:
    """Every number of the description, then the payload, in the order of ``p``."""
    out: list[Entry] = []
    for i, j in enumerate(d["joints"], start=1):
        pre, jn = f"j{i}_", j["name"]
        pos, force, vel = _units(j["kind"])
        for k, v in zip(XYZ, j["origin_xyz_m"]):
            out.append(Entry(f"{pre}origin_{k}_m", v, "m", f"joint {jn!r} origin {k}"))
        if any(j["origin_rpy_rad"]):  # a zero rotation is structure (see template), not an entry
            for k, v in zip(RPY, j["origin_rpy_rad"]):
                out.append(Entry(f"{pre}origin_{k}_rad", v, "rad", f"joint {jn!r} origin {k}"))
        inert = j["inertial"]
        if inert is not None:
            out.append(Entry(f"{pre}mass_kg", inert["mass_kg"], "kg", f"mass of the link of joint {jn!r}", "positive"))
            for k, v in zip(XYZ, inert["com_m"]):
                out.append(Entry(f"{pre}com_{k}_m", v, "m", f"centre of mass of the link of joint {jn!r}, {k}"))
            t = inert["inertia_kg_m2"]
            if isinstance(t, list):
                for k, r, c in TENSOR:
                    out.append(Entry(f"{pre}i{k}_kg_m2", t[r][c], "kg*m^2",
                                     f"inertia of the link of joint {jn!r}, {k}"))
            else:
                out.append(Entry(f"{pre}inertia_kg_m2", t, "kg*m^2",
                                 f"inertia of the link of joint {jn!r} about the joint axis", "nonnegative"))
        if j["kind"] in MOVING:
            out.append(Entry(f"{pre}damping", j["damping"], f"{force}*s/{pos}", f"viscous damping of {jn!r}",
                             "nonnegative"))
        if j["friction"] is not None:
            f = j["friction"]
            out.append(Entry(f"{pre}coulomb", f["coulomb"], force, f"Coulomb friction of {jn!r}", "nonnegative"))
            out.append(Entry(f"{pre}stribeck", f["stribeck"], force, f"Stribeck friction of {jn!r}", "nonnegative"))
            out.append(Entry(f"{pre}stribeck_velocity", f["stribeck_velocity"], vel,
                             f"Stribeck velocity of {jn!r}", "positive"))
        if j["drive"] is not None:
            dr = j["drive"]
            out.append(Entry(f"{pre}rotor_inertia_kg_m2", dr["rotor_inertia_kg_m2"], "kg*m^2",
                             f"rotor inertia of {jn!r}", "nonnegative"))
            out.append(Entry(f"{pre}gear_ratio", dr["gear_ratio"], f"rad/{pos}", f"gear ratio of {jn!r}"))
            if dr["motor_torque_limit_N_m"] is not None:
                out.append(Entry(f"{pre}motor_torque_limit_N_m", dr["motor_torque_limit_N_m"], "N*m",
                                 f"motor torque limit of {jn!r}", "positive"))
        if j["limits"] is not None:
            for k, unit in (("lower", pos), ("upper", pos), ("velocity", vel), ("effort", force)):
                if j["limits"][k] is not None:
                    out.append(Entry(f"{pre}{k}_limit", j["limits"][k], unit, f"{k} limit of {jn!r}"))
    for k, v in zip(XYZ, d["tool_xyz_m"]):
        out.append(Entry(f"tool_{k}_m", v, "m", f"tool point in the last link's frame, {k}"))
    if any(d["tool_rpy_rad"]):
        for k, v in zip(RPY, d["tool_rpy_rad"]):
            out.append(Entry(f"tool_{k}_rad", v, "rad", f"tool frame in the last link's frame, {k}"))
    for k, v in zip(XYZ, d["gravity_m_s2"]):
        out.append(Entry(f"g_{k}_m_s2", v, "m/s^2", f"gravity in the base frame, {k}"))
    out.append(Entry("m_p", 0.0, "kg", "payload mass at the tool point", "nonnegative"))
    out.append(Entry("I_p", 0.0, "kg*m^2", "payload inertia about the last moving joint's axis", "nonnegative"))
    return out


def values(d: dict, m_p: float = 0.0, I_p: float = 0.0) -> np.ndarray:
    """The numeric ``p`` of a description (with a payload)."""
    v = np.array([e.value for e in parameters(d)], dtype=float)
    v[-2:] = m_p, I_p
    return v


def structure(d: dict) -> dict:
    """What the derived functions depend on besides ``p``: kinds, unit axes, optional parts, angles."""

    def shape(j: dict) -> dict:
        inert = j["inertial"]
        return {
            "kind": j["kind"],
            "axis": [float(a) for a in _unit(j["axis"])] if j["kind"] in MOVING else None,
            "inertial": None if inert is None else ("tensor" if isinstance(inert["inertia_kg_m2"], list) else "scalar"),
            "friction": j["friction"] is not None,
            "drive": None if j["drive"] is None else j["drive"]["motor_torque_limit_N_m"] is not None,
            "limits": None if j["limits"] is None else sorted(k for k, v in j["limits"].items() if v is not None),
        }

    return {"angles": d["angles"], "joints": [shape(j) for j in d["joints"]]}


def structure_digest(d: dict) -> str:
    """sha256 of :func:`structure` (a compiled module's cache key besides the compiler's own)."""
    return hashlib.sha256(json.dumps(structure(d), sort_keys=True, separators=(",", ":")).encode()).hexdigest()


def _unit(a) -> np.ndarray:
    a = np.asarray(a, dtype=float)
    return a / np.linalg.norm(a)


#: the placeholders of :func:`template`, by quantity. The check of a module built from a template draws
#: p around them (0.5 to 1.5 times each), so they make a well-conditioned arm: a diagonally dominant
#: inertia tensor, masses and lengths of one order.
PLACEHOLDER = {
    "xyz_m": [0.1, 0.2, 0.3],
    "rpy_rad": [0.1, 0.2, 0.3],
    "mass_kg": 1.0,
    "com_m": [0.05, 0.05, 0.05],
    "inertia_tensor_kg_m2": [[0.1, 0.01, 0.01], [0.01, 0.1, 0.01], [0.01, 0.01, 0.1]],
    "inertia_kg_m2": 0.1,
    "damping": 0.1,
    "friction": {"coulomb": 0.1, "stribeck": 0.1, "stribeck_velocity": 0.1},
    "rotor_inertia_kg_m2": 1e-4,
    "gear_ratio": 10.0,
    "motor_torque_limit_N_m": 1.0,
    "limit": 1.0,
    "gravity_m_s2": [0.0, 0.0, -9.81],
}


def template(d: dict) -> dict:
    """``d`` with every number of ``p`` replaced by a placeholder (:data:`PLACEHOLDER`), and its names
    of links and of the chain by fixed ones.

    What stays: the kinds, the axes (exactly), the joint names, ``angles``, which optional parts exist
    (inertial, friction, drive, its torque limit, each limit) and whether an inertia is a tensor or one
    number, and whether each ``origin_rpy_rad`` and ``tool_rpy_rad`` is all zero (the closed-form IK
    needs it). Two descriptions with one template have the same derived functions of ``p``;
    ``values(d)`` is the ``p`` of ``d`` itself.
    """
    ph = PLACEHOLDER

    def rot(v: list) -> list:
        return list(ph["rpy_rad"]) if any(v) else [0.0, 0.0, 0.0]

    def joint(i: int, j: dict) -> dict:
        inert = j["inertial"]
        if inert is not None:
            tensor = isinstance(inert["inertia_kg_m2"], list)
            inert = {"mass_kg": ph["mass_kg"], "com_m": list(ph["com_m"]),
                     "inertia_kg_m2": [list(r) for r in ph["inertia_tensor_kg_m2"]] if tensor else ph["inertia_kg_m2"]}
        drive = j["drive"]
        if drive is not None:
            lim = drive["motor_torque_limit_N_m"]
            drive = {"rotor_inertia_kg_m2": ph["rotor_inertia_kg_m2"], "gear_ratio": ph["gear_ratio"],
                     "motor_torque_limit_N_m": None if lim is None else ph["motor_torque_limit_N_m"]}
        limits = j["limits"]
        if limits is not None:
            limits = {k: None if v is None else ph["limit"] for k, v in limits.items()}
        return {
            "name": j["name"],
            "kind": j["kind"],
            "link": f"link{i}",
            "origin_xyz_m": list(ph["xyz_m"]),
            "origin_rpy_rad": rot(j["origin_rpy_rad"]),
            "axis": list(j["axis"]),
            "inertial": inert,
            "damping": ph["damping"] if j["kind"] in MOVING else 0.0,
            "friction": None if j["friction"] is None else dict(ph["friction"]),
            "drive": drive,
            "limits": limits,
        }

    return {
        **{k: v for k, v in d.items() if k not in ("name", "base_link", "tool_link", "joints")},
        "name": "chain",
        "base_link": "base",
        "tool_link": "tool",
        "tool_xyz_m": list(ph["xyz_m"]),
        "tool_rpy_rad": rot(d["tool_rpy_rad"]),
        "gravity_m_s2": list(ph["gravity_m_s2"]),
        "joints": [joint(i, j) for i, j in enumerate(d["joints"], start=1)],
    }


def ik_kind(d: dict) -> str | None:
    """``"planar_2r"``, ``"rrpr"`` or None: the chains with a closed-form inverse kinematics.

    Planar 2R: two rotary joints about z, no rotation in any origin, the links in the x-y plane
    (origins and tool with z = 0 where they matter). RRPR SCARA: rotary, rotary, prismatic, rotary, all
    axes along z (the prismatic one along +-z), no rotation in the origins. Shapes only; the numbers
    are in ``p``.
    """
    mv = [j for j in d["joints"] if j["kind"] in MOVING]
    if any(j["kind"] == "fixed" for j in d["joints"]) or any(any(j["origin_rpy_rad"]) for j in d["joints"]):
        return None
    if any(d["tool_rpy_rad"]):
        return None
    z = [np.allclose(_unit(j["axis"]), [0, 0, 1], rtol=0, atol=1e-15) for j in mv]
    kinds = tuple("P" if j["kind"] == "prismatic" else "R" for j in mv)
    if kinds == ("R", "R") and all(z):
        return "planar_2r"
    if kinds == ("R", "R", "P", "R") and z[0] and z[1] and z[3] and np.allclose(
        np.abs(_unit(mv[2]["axis"])), [0, 0, 1], rtol=0, atol=1e-15
    ):
        return "rrpr"
    return None


