"""Configuration of the ``zhang`` commands: their sections, defaults and translation into a scenario.

The sections ``[arm]``, ``[drive]``, ``[pid]``, ``[trajectory]``, ``[simulation]`` and
``[evaluation]`` describe the closed loop; their defaults are the ``zhang``
scenario preset, read through :data:`TO_SCENARIO` (one table, both ways).
``[design]``, ``[load_study]`` and ``[tuner]`` configure the studies (defaults in
the shipped ``preset.toml``). Every field may be overridden by a TOML file or
``--set SECTION.KEY=VALUE``; unknown sections or keys, wrong types and
non-finite numbers are errors (ParameterError) raised before anything is
computed, by the package's one strict loader (:mod:`scarapid.config`).
"""

from __future__ import annotations

import copy
import functools
import os
import tomllib
from dataclasses import dataclass
from importlib import resources

from scarapid import config
from scarapid._typing import JSONDict
from scarapid.config import Pair, at_least, key, nonnegative, positive, seed_below
from scarapid.errors import ParameterError, ScarapidError
from scarapid.scenario import Scenario, load_scenario
from scarapid.simulate import METHODS
from scarapid.zhang import drive

#: the scenario preset the ``zhang`` commands stand on
PRESET = "zhang"

#: (zhang section, zhang key) <-> (scenario section, scenario key)
TO_SCENARIO: dict[tuple[str, str], tuple[str, str]] = {
    ("arm", "convention"): ("arm", "convention"),
    ("arm", "m1"): ("arm", "m1"),
    ("arm", "m2"): ("arm", "m2"),
    ("arm", "m3"): ("payload", "mass_kg"),
    ("drive", "J_eff"): ("controller", "J_eff_kg_m2"),
    ("drive", "J_eff_m3"): ("controller", "J_eff_payload_kg"),
    ("drive", "B_eff"): ("controller", "motor_damping_Nm_s_rad"),
    ("pid", "KP"): ("controller", "KP"),
    ("pid", "KI"): ("controller", "KI"),
    ("pid", "KD"): ("controller", "KD"),
    ("trajectory", "start"): ("reference", "start_m"),
    ("trajectory", "end"): ("reference", "end_m"),
    ("trajectory", "t_f"): ("reference", "t_f_s"),
    ("trajectory", "t_b"): ("reference", "t_b_s"),
    ("trajectory", "v"): ("reference", "speed_m_s"),
    ("trajectory", "branch"): ("reference", "branch"),
    ("simulation", "formulation"): ("controller", "formulation"),
    ("simulation", "method"): ("simulation", "method"),
    ("simulation", "dt"): ("simulation", "dt"),
    ("simulation", "rtol"): ("simulation", "rtol"),
    ("simulation", "atol"): ("simulation", "atol"),
    ("simulation", "divergence_bound"): ("simulation", "divergence_bound"),
    ("simulation", "coupling"): ("controller", "coupling"),
    ("evaluation", "N"): ("requirement", "J_samples"),
    ("evaluation", "e_tf_max_mm"): ("requirement", "e_tf_max_mm"),
    ("evaluation", "J_max_mm2"): ("requirement", "J_max_mm2"),
}


# ---- the sections (types and ranges; the drive and gain checks are the design functions') ----
@dataclass(frozen=True)
class ArmSection:
    convention: str = key(choices=("physical", "paper"), doc="physical (I = m L^2/12) or paper (7/12, gravity)")
    m1: float = key(unit="kg", check=positive, doc="mass of link 1 (assumed)")
    m2: float = key(unit="kg", check=positive, doc="mass of link 2 (assumed)")
    m3: float = key(unit="kg", check=nonnegative, doc="gripper and load at the tip (assumed)")


@dataclass(frozen=True)
class DriveSection:
    J_eff: Pair = key(unit="kg*m^2", doc="effective inertia per joint at J_eff_m3")
    J_eff_m3: float = key(unit="kg", check=nonnegative, doc="tip mass at which J_eff holds")
    B_eff: Pair = key(unit="N*m*s/rad", doc="effective damping per joint")


@dataclass(frozen=True)
class PidSection:
    KP: Pair = key(unit="N*m/rad", doc="proportional gains")
    KI: Pair = key(unit="N*m/(rad*s)", doc="integral gains")
    KD: Pair = key(unit="N*m*s/rad", doc="derivative gains")


@dataclass(frozen=True)
class DesignSection:
    p: Pair = key(unit="1/s", doc="real pole per joint")
    zeta: Pair = key(doc="damping ratio per joint")
    omega_n: Pair = key(unit="rad/s", doc="natural frequency per joint")


@dataclass(frozen=True)
class TrajectorySection:
    start: Pair = key(unit="m", doc="path start")
    end: Pair = key(unit="m", doc="path end")
    t_f: float = key(unit="s", doc="move time")
    t_b: float | None = key(None, unit="s", doc="blend time (or v)")
    v: float | None = key(None, unit="m/s", doc="cruise speed along the path (instead of t_b)")
    branch: int = key(1, doc="elbow branch +1 or -1")


@dataclass(frozen=True)
class SimulationSection:
    formulation: str = key(choices=("I", "II"), doc="I: (beta, beta_dot, z); II: Eq. 36")
    method: str = key(choices=tuple(METHODS), doc="integration method")
    dt: float = key(unit="s", check=positive, doc="step of the fixed-step methods")
    rtol: float = key(check=positive, doc="dopri5 relative tolerance")
    atol: float = key(check=positive, doc="dopri5 absolute tolerance")
    divergence_bound: float = key(check=positive, doc="a state beyond this is divergence")
    coupling: float = key(check=lambda v: None if v in (0.0, 1.0) else "must be 1 (on) or 0 (off)",
                          doc="1: coupled links; 0: coupling torques off")


@dataclass(frozen=True)
class EvaluationSection:
    N: int = key(check=positive, doc="evaluation points of J")
    e_tf_max_mm: float = key(unit="mm", check=positive, doc="requirement on |e(t_f)|")
    J_max_mm2: float = key(unit="mm^2", check=positive, doc="requirement on J")


@dataclass(frozen=True)
class LoadStudySection:
    m3_max: float = key(unit="kg", check=positive, doc="upper end of the scan")
    n_m3: int = key(check=at_least(2), doc="scan points")
    n_path_samples: int = key(check=at_least(2), doc="linearisation points along the path")
    hold: float = key(unit="s", check=positive, doc="time at rest after t_f for the nonlinear test")
    tol: float = key(unit="kg", check=positive, doc="width of the nonlinear bisection bracket")


@dataclass(frozen=True)
class TunerSection:
    p: Pair = key(unit="1/s", doc="[low, high] of each joint's real pole")
    zeta: Pair = key(doc="[low, high] of the damping ratio")
    omega_n: Pair = key(unit="rad/s", doc="[low, high] of the natural frequency")
    KP_max: float = key(unit="N*m/rad", doc="gain bound")
    KI_max: float = key(unit="N*m/(rad*s)", doc="gain bound")
    KD_max: float = key(unit="N*m*s/rad", doc="gain bound")
    popsize: int = key(check=at_least(1), doc="differential evolution population per dimension")
    maxiter: int = key(check=at_least(1), doc="generations")
    seed: int = key(check=seed_below(32), doc="seed of the search")
    n_threads: int = key(check=at_least(1), doc="threads of the batch simulations")
    robust_n: int = key(check=at_least(1), doc="m3 samples in [0, 2 m3] for the robustness report")


SECTIONS = {
    "arm": ArmSection,
    "drive": DriveSection,
    "pid": PidSection,
    "design": DesignSection,
    "trajectory": TrajectorySection,
    "simulation": SimulationSection,
    "evaluation": EvaluationSection,
    "load_study": LoadStudySection,
    "tuner": TunerSection,
}


@functools.cache
def _preset() -> JSONDict:
    """The defaults of every section as a nested dict (the scenario preset and ``preset.toml``)."""
    sc = load_scenario(PRESET).to_mapping()  # every key, defaults included
    cfg: JSONDict = {s: {} for s in SECTIONS}
    for (zs, zk), (ss, sk) in TO_SCENARIO.items():
        if sk in sc.get(ss, {}):
            cfg[zs][zk] = copy.deepcopy(sc[ss][sk])
    text = resources.files("scarapid.zhang").joinpath("preset.toml").read_text()
    cfg.update(tomllib.loads(text))
    return cfg


def preset() -> JSONDict:
    """The defaults of every section as a nested dict (the scenario preset and ``preset.toml``)."""
    return copy.deepcopy(_preset())


def _validate(cfg: JSONDict, source: str) -> JSONDict:
    unknown = [s for s in cfg if s not in SECTIONS]
    if unknown:
        raise ParameterError(f"{source}: unknown config section [{unknown[0]}]; valid: {', '.join(SECTIONS)}")
    for section, cls in SECTIONS.items():
        config.build(cls, cfg[section], f"config [{section}]", what="config key")
    tr = cfg["trajectory"]
    if "t_b" in tr and "v" in tr:
        raise ParameterError(f"{source}: give [trajectory] t_b or v, not both")
    return cfg


def merge(base: JSONDict, override: JSONDict, source: str) -> JSONDict:
    """``base`` updated with ``override`` ({section: {key: value}}); every key must be a declared one.

    Parameters
    ----------
    source : str
        Where ``override`` comes from, for error messages.
    """
    out = copy.deepcopy(base)
    for section, body in override.items():
        if section not in SECTIONS:
            raise ParameterError(f"{source}: unknown config section [{section}]; valid: {', '.join(SECTIONS)}")
        if not isinstance(body, dict):
            raise ParameterError(f"{source}: [{section}] must be a table")
        valid = config.fields_of(SECTIONS[section])
        for k, v in body.items():
            if k not in valid:
                raise ParameterError(f"{source}: unknown config key [{section}] {k}; valid: {', '.join(valid)}")
            out[section][k] = v
        if section == "trajectory" and "v" in body and "t_b" not in body:
            out["trajectory"].pop("t_b", None)
        if section == "trajectory" and "t_b" in body and "v" not in body:
            out["trajectory"].pop("v", None)
    return _validate(out, source)


def load(path: str | os.PathLike[str] | None = None, overrides: JSONDict | None = None) -> JSONDict:
    """Defaults, then the TOML file at ``path``, then ``overrides`` ({section: {key: value}})."""
    cfg = _validate(preset(), "preset")
    if path is not None:
        cfg = merge(cfg, config.read_toml(path), str(path))
    if overrides:
        cfg = merge(cfg, overrides, "command line")
    return cfg


def parse_assignment(text: str) -> JSONDict:
    """``"section.key=value"`` (value in TOML syntax) -> {section: {key: value}}.

    Parameters
    ----------
    text : str
        The assignment, e.g. ``"pid.KP=[9, 4]"``.
    """
    path, value = config.parse_assignment(text)
    section, name, index = config.parse_path(path)
    if index:
        raise ParameterError(f"--set {path}: address the whole list, e.g. {section}.{name}=[1, 2]")
    return {section: {name: value}}


def deep_update(a: JSONDict, b: JSONDict) -> JSONDict:
    """``a`` with the sections of ``b`` merged in (in place)."""
    for s, body in b.items():
        a.setdefault(s, {}).update(body)
    return a


def scenario_document(cfg: JSONDict) -> JSONDict:
    """The scenario (a TOML-shaped mapping) that ``cfg`` describes."""
    doc: dict[str, JSONDict] = {
        "arm": {"model": "zhang"},
        "reference": {"kind": "lspb"},
        "controller": {"kind": "drive_pid"},
        "payload": {"kind": "constant"},
        "simulation": {},
        "requirement": {},
    }
    for (zs, zk), (ss, sk) in TO_SCENARIO.items():
        if zk in cfg[zs]:
            doc[ss][sk] = copy.deepcopy(cfg[zs][zk])
    doc["simulation"]["t_end"] = cfg["trajectory"]["t_f"]
    return doc


def scenario(cfg: JSONDict) -> Scenario:
    """The validated :class:`~scarapid.Scenario` of ``cfg`` (errors name the zhang keys)."""
    drive.Gains.of(cfg["pid"]["KP"], cfg["pid"]["KI"], cfg["pid"]["KD"])  # messages in the paper's terms
    drive.check_drive(cfg["drive"]["J_eff"], cfg["drive"]["B_eff"])
    try:
        return load_scenario(scenario_document(cfg))
    except ScarapidError as exc:
        raise type(exc)(to_zhang_names(str(exc))) from None


def to_zhang_names(message: str) -> str:
    """A scenario message with its ``[section] key`` names replaced by the zhang configuration's."""
    for (zs, zk), (ss, sk) in TO_SCENARIO.items():
        message = message.replace(f"[{ss}] {sk}", f"[{zs}] {zk}")
    return message.replace("[simulation] t_end", "[trajectory] t_f").replace("[reference]:", "[trajectory]:")
