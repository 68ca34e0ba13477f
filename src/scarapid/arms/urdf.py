"""Reading a chain from a URDF file (yourdfpy, the ``urdf`` extra).

yourdfpy parses the robot (links, joints, types, axes, limits, dynamics, inertials); the origins'
``xyz`` and ``rpy`` attributes and the ``<scarapid_*>`` extensions of :func:`~scarapid.arms.chain.to_urdf`
are read from the same XML text with lxml (a yourdfpy dependency), so that the numbers are exactly
the file's: yourdfpy keeps origins only as 4 x 4 matrices.
"""

from __future__ import annotations

import io
from collections.abc import Sequence
from os import PathLike
from pathlib import Path
from typing import Any

import numpy as np

from scarapid._optional import require
from scarapid.arms.chain import GRAVITY, MOVING, Chain, Drive, Friction, Inertial, Joint, Limits, rpy_matrix
from scarapid.errors import ParameterError

#: relative tolerance of recognising a tensor I a a^T (the scalar inertia form) in a file
SCALAR_TOL = 1e-12


def _floats(text: str | None, where: str, default: str = "0 0 0") -> tuple[float, ...]:
    try:
        return tuple(float(x) for x in (default if text is None else text).split())
    except ValueError:
        raise ParameterError(f"{where} must be numbers, got {text!r}") from None


def _origin(elem: Any, where: str) -> tuple[tuple[float, ...], tuple[float, ...]]:
    o = None if elem is None else elem.find("origin")
    if o is None:
        return (0.0, 0.0, 0.0), (0.0, 0.0, 0.0)
    return _floats(o.get("xyz"), f"{where} origin xyz"), _floats(o.get("rpy"), f"{where} origin rpy")


def _opt(v: object) -> float | None:
    return None if v is None else float(v)  # type: ignore[arg-type]


def from_urdf(
    source: str | PathLike[str],
    base_link: str | None = None,
    tool_link: str | None = None,
    *,
    gravity_m_s2: Sequence[float] | None = None,
) -> Chain:
    """The chain of a URDF file (or URDF text) from ``base_link`` to ``tool_link``.

    Parameters
    ----------
    source : path or str
        A ``.urdf`` file, or URDF XML text (a string starting with ``<``).
    base_link, tool_link : str, optional
        The chain's ends, needed when the file holds more than one chain (default: the root link,
        and the end of the only chain from it). The tool point is the origin of ``tool_link``.
    gravity_m_s2 : 3 numbers, optional
        Gravity in the base frame (default: the file's ``<scarapid_chain>`` or -9.81 m/s^2 along z).

    Raises
    ------
    ParameterError
        A tree without ``tool_link``, a closed loop, an unsupported joint type, a missing inertial
        or any invalid value, naming the joint or link.
    """
    yourdfpy = require("yourdfpy")
    from lxml import etree  # installed with yourdfpy

    if isinstance(source, str) and source.lstrip().startswith("<"):
        raw, what = source.encode(), "URDF text"
    else:
        path = Path(source)
        if not path.is_file():
            raise ParameterError(f"URDF file {str(path)!r} does not exist")
        raw, what = path.read_bytes(), str(path)
    try:
        root = etree.fromstring(raw, etree.XMLParser(remove_blank_text=True))
        robot = yourdfpy.URDF.load(io.BytesIO(raw), build_scene_graph=False, load_meshes=False).robot
    except Exception as exc:  # lxml and yourdfpy raise many kinds
        raise ParameterError(f"{what}: not a readable URDF ({type(exc).__name__}: {exc})") from None
    try:
        return _chain(robot, root, base_link, tool_link, gravity_m_s2)
    except ParameterError as exc:
        raise ParameterError(f"{what}: {exc}") from None


def _chain(robot: Any, root: Any, base: str | None, tool: str | None, gravity: Sequence[float] | None) -> Chain:
    links = {ln.name: ln for ln in robot.links}
    joints = {j.name: j for j in robot.joints}
    xml_joints = {e.get("name"): e for e in root.findall("joint")}
    xml_links = {e.get("name"): e for e in root.findall("link")}
    parent_of: dict[str, Any] = {}
    children: dict[str, list[Any]] = {}
    for j in robot.joints:
        for end in (j.parent, j.child):
            if end not in links:
                raise ParameterError(f"joint {j.name!r} names link {end!r}, which the file does not define")
        if j.child in parent_of:
            raise ParameterError(
                f"link {j.child!r} is the child of joints {parent_of[j.child].name!r} and {j.name!r}: "
                "a closed loop, not a serial chain"
            )
        parent_of[j.child] = j
        children.setdefault(j.parent, []).append(j)
    if base is None:
        roots = [n for n in links if n not in parent_of]
        if len(roots) != 1:
            raise ParameterError(
                f"the file has {len(roots)} root links {roots} (a closed loop has none); name the base_link"
            )
        base = roots[0]
    if base not in links:
        raise ParameterError(f"base_link {base!r} is not a link of the file")
    if tool is None:
        path, at = [], base
        while children.get(at):
            kids = children[at]
            if len(kids) > 1:
                raise ParameterError(
                    f"link {at!r} has the child joints {[k.name for k in kids]}: a tree; name the tool_link"
                )
            path.append(kids[0])
            at = kids[0].child
            if len(path) > len(joints):
                raise ParameterError(f"joint {kids[0].name!r} closes a loop")
    else:
        if tool not in links:
            raise ParameterError(f"tool_link {tool!r} is not a link of the file")
        path, at = [], tool
        while at != base:
            if at not in parent_of:
                raise ParameterError(f"tool_link {tool!r} is not in the chain from base_link {base!r}")
            path.append(parent_of[at])
            at = parent_of[at].parent
            if len(path) > len(joints):
                raise ParameterError(f"joint {path[-1].name!r} closes a loop")
        path.reverse()
    if not path:
        raise ParameterError(f"the chain from base_link {base!r} has no joints (n = 0)")
    tool_xyz, tool_rpy = (0.0, 0.0, 0.0), (0.0, 0.0, 0.0)
    last = path[-1]
    if last.type == "fixed" and links[last.child].inertial is None and len(path) > 1:
        tool_xyz, tool_rpy = _origin(xml_joints[last.name], f"joint {last.name!r}")  # type: ignore[assignment]
        path = path[:-1]
    tool_name = last.child
    out = []
    for j in path:
        out.append(_joint(j, xml_joints[j.name], links[j.child], xml_links[j.child]))
    ext = root.find("scarapid_chain")
    g = gravity
    if g is None:
        g = GRAVITY if ext is None or ext.get("gravity_m_s2") is None else _floats(ext.get("gravity_m_s2"), "gravity")
    angles = "relative" if ext is None else ext.get("angles", "relative")
    return Chain(tuple(out), robot.name or "arm", base, tool_name, tool_xyz, tool_rpy, tuple(g), angles)  # type: ignore[arg-type]


def _joint(j: Any, xj: Any, link: Any, xl: Any) -> Joint:
    where = f"joint {j.name!r}"
    if j.type not in (*MOVING, "fixed"):
        raise ParameterError(f"{where}: type {j.type!r} is not supported (revolute, prismatic, continuous, fixed)")
    if j.mimic is not None:
        raise ParameterError(f"{where}: mimic joints are not supported")
    xyz, rpy = _origin(xj, where)
    axis = tuple(float(a) for a in (j.axis if j.axis is not None else (1.0, 0.0, 0.0)))
    inertial = None
    if link.inertial is not None:
        li = link.inertial
        if li.mass is None:
            raise ParameterError(f"{where}: link {link.name!r} has an inertial without <mass>")
        com, irpy = _origin(xl.find("inertial"), f"link {link.name!r} inertial")
        tensor = np.zeros((3, 3)) if li.inertia is None else np.asarray(li.inertia, dtype=float)
        if any(irpy):
            R = rpy_matrix(irpy)
            tensor = R @ tensor @ R.T
        inertia: Any = tuple(tuple(float(x) for x in row) for row in tensor)
        if j.type in MOVING:
            a = np.asarray(axis) / np.linalg.norm(axis) if np.linalg.norm(axis) > 0 else np.zeros(3)
            s = float(np.trace(tensor))
            if np.allclose(tensor, s * np.outer(a, a), rtol=0, atol=SCALAR_TOL * max(abs(s), 1e-300)):
                inertia = s  # the scalar form: the moment about the joint axis
        inertial = Inertial(float(li.mass), com, inertia)  # type: ignore[arg-type]
    lim = j.limit
    limits = None
    if lim is not None and j.type in MOVING:
        # URDF: a continuous joint's lower and upper are ignored; an effort or velocity of 0 is none
        pos = (None, None) if j.type == "continuous" else (_opt(lim.lower), _opt(lim.upper))
        limits = Limits(*pos, _opt(lim.velocity) or None, _opt(lim.effort) or None)
    dyn = j.dynamics
    damping = 0.0 if dyn is None or dyn.damping is None else float(dyn.damping)
    friction = None
    if dyn is not None and dyn.friction is not None:
        sx = xj.find("scarapid_friction")
        extra = {} if sx is None else {k: float(v) for k, v in sx.attrib.items()}
        friction = Friction(float(dyn.friction), **extra)
    drive = None
    dx = xj.find("scarapid_drive")
    if dx is not None:
        a = dict(dx.attrib)
        lim_t = a.get("motor_torque_limit_N_m")
        drive = Drive(float(a["rotor_inertia_kg_m2"]), float(a["gear_ratio"]), None if lim_t is None else float(lim_t))
    return Joint(j.name, j.type, j.child, xyz, rpy, axis, inertial, damping, friction, drive, limits)  # type: ignore[arg-type]
