"""Configuration: the shipped preset, a user TOML file and key overrides.

Every field of ``preset.toml`` may be overridden; unknown sections or keys,
wrong types and non-finite numbers are errors (ParameterError), raised
before anything is computed or written.
"""

from __future__ import annotations

import copy
import math
import tomllib
from importlib import resources
from pathlib import Path

from scarapid.errors import ParameterError

#: keys allowed in addition to the preset's (alternatives with no preset value)
OPTIONAL = {("trajectory", "v")}


def preset() -> dict:
    """The shipped preset (SPEC §4) as a nested dict."""
    text = resources.files("scarapid.zhang").joinpath("preset.toml").read_text()
    return tomllib.loads(text)


def _check_value(section: str, key: str, value, like) -> object:
    where = f"config [{section}] {key}"
    if isinstance(value, float) and not math.isfinite(value):
        raise ParameterError(f"{where} must be finite, got {value}")
    if isinstance(value, list):
        for i, v in enumerate(value):
            if isinstance(v, bool) or not isinstance(v, int | float):
                raise ParameterError(f"{where}[{i}] must be a number, got {v!r}")
            if not math.isfinite(v):
                raise ParameterError(f"{where}[{i}] must be finite, got {v}")
        if like is not None and isinstance(like, list) and len(value) != len(like):
            raise ParameterError(f"{where} needs {len(like)} values, got {len(value)}")
        return [float(v) for v in value]
    if like is None:
        if isinstance(value, bool) or not isinstance(value, int | float):
            raise ParameterError(f"{where} must be a number, got {value!r}")
        return float(value)
    if isinstance(like, str):
        if not isinstance(value, str):
            raise ParameterError(f"{where} must be a string, got {value!r}")
        return value
    if isinstance(like, list):
        raise ParameterError(f"{where} must be a list of {len(like)} numbers, got {value!r}")
    if isinstance(value, bool) or not isinstance(value, int | float):
        raise ParameterError(f"{where} must be a number, got {value!r}")
    if isinstance(like, int) and not isinstance(like, bool):
        if float(value) != int(value):
            raise ParameterError(f"{where} must be an integer, got {value!r}")
        return int(value)
    return float(value)


def merge(base: dict, override: dict, source: str) -> dict:
    """``base`` updated with ``override``; every key must exist in the preset."""
    out = copy.deepcopy(base)
    ref = preset()
    for section, body in override.items():
        if section not in ref:
            raise ParameterError(f"{source}: unknown config section [{section}]; valid: {', '.join(ref)}")
        if not isinstance(body, dict):
            raise ParameterError(f"{source}: [{section}] must be a table")
        for key, value in body.items():
            if key not in ref[section] and (section, key) not in OPTIONAL:
                raise ParameterError(
                    f"{source}: unknown config key [{section}] {key}; valid: "
                    + ", ".join([*ref[section], *(k for s, k in OPTIONAL if s == section)])
                )
            out[section][key] = _check_value(section, key, value, ref[section].get(key))
        if section == "trajectory" and "v" in body:
            if "t_b" in body:
                raise ParameterError(f"{source}: give [trajectory] t_b or v, not both")
            out["trajectory"].pop("t_b", None)
        if section == "trajectory" and "t_b" in body:
            out["trajectory"].pop("v", None)
    return out


def load(path=None, overrides: dict | None = None) -> dict:
    """Preset, then the TOML file at ``path``, then ``overrides`` ({section: {key: value}})."""
    cfg = preset()
    if path is not None:
        p = Path(path)
        try:
            user = tomllib.loads(p.read_text())
        except FileNotFoundError:
            raise ParameterError(f"config file {p} does not exist") from None
        except tomllib.TOMLDecodeError as exc:
            raise ParameterError(f"config file {p} is not valid TOML: {exc}") from None
        cfg = merge(cfg, user, str(p))
    if overrides:
        cfg = merge(cfg, overrides, "command line")
    return cfg


def parse_assignment(text: str) -> dict:
    """``"section.key=value"`` (value in TOML syntax) -> {section: {key: value}}."""
    if "=" not in text or "." not in text.split("=", 1)[0]:
        raise ParameterError(f"--set needs SECTION.KEY=VALUE, got {text!r}")
    lhs, rhs = text.split("=", 1)
    section, key = lhs.strip().split(".", 1)
    try:
        value = tomllib.loads(f"v = {rhs.strip()}")["v"]
    except tomllib.TOMLDecodeError:
        value = rhs.strip()  # a bare word is a string
    return {section: {key: value}}


def deep_update(a: dict, b: dict) -> dict:
    for s, body in b.items():
        a.setdefault(s, {}).update(body)
    return a


def build(cfg: dict):
    """(Setup, Requirement, simulation options, PoleDesign) from a merged config, all validated."""
    import scarapid
    from scarapid.zhang.closed_loop import Requirement, Setup
    from scarapid.zhang.drive import Gains, PoleDesign, solve_drive
    from scarapid.zhang.trajectory import Path

    a = cfg["arm"]
    if a["convention"] not in ("physical", "paper"):
        raise ParameterError(
            f"config [arm] convention must be 'physical' or 'paper', got {a['convention']!r}"
        )
    for k in ("m1", "m2"):
        if not a[k] > 0:
            raise ParameterError(f"config [arm] {k} must be > 0 kg, got {a[k]}")
    if not a["m3"] >= 0:
        raise ParameterError(f"config [arm] m3 must be >= 0 kg, got {a['m3']}")
    d = cfg["drive"]
    if not d["J_eff_m3"] >= 0:
        raise ParameterError(f"config [drive] J_eff_m3 must be >= 0 kg, got {d['J_eff_m3']}")
    ref_arm = scarapid.model("zhang", convention=a["convention"], m1=a["m1"], m2=a["m2"], m_p=d["J_eff_m3"])
    drive = solve_drive(d["J_eff"], d["B_eff"], ref_arm)
    arm = ref_arm.with_params(m_p=a["m3"])
    g = cfg["pid"]
    gains = Gains.of(g["KP"], g["KI"], g["KD"])
    tr = cfg["trajectory"]
    branch = tr["branch"]
    path = Path.make(
        tr["start"],
        tr["end"],
        tr["t_f"],
        t_b=tr.get("t_b"),
        v=tr.get("v"),
        branch=int(branch) if branch in (1, -1) else branch,
    )
    s = cfg["simulation"]
    if s["formulation"] not in ("I", "II"):
        raise ParameterError(f"config [simulation] formulation must be 'I' or 'II', got {s['formulation']!r}")
    if s["method"] not in ("ab4", "rk4", "dopri5"):
        raise ParameterError(
            f"config [simulation] method must be 'ab4', 'rk4' or 'dopri5', got {s['method']!r}"
        )
    for k in ("dt", "rtol", "atol", "divergence_bound"):
        if not s[k] > 0:
            raise ParameterError(f"config [simulation] {k} must be > 0, got {s[k]}")
    if s["coupling"] not in (0.0, 1.0):
        raise ParameterError(f"config [simulation] coupling must be 1 (on) or 0 (off), got {s['coupling']}")
    ev = cfg["evaluation"]
    if not ev["N"] >= 1:
        raise ParameterError(f"config [evaluation] N must be >= 1, got {ev['N']}")
    req = Requirement(ev["e_tf_max_mm"], ev["J_max_mm2"], int(ev["N"]))
    de = cfg["design"]
    design = PoleDesign.of(de["p"], de["zeta"], de["omega_n"])
    setup = Setup(arm, drive, gains, path, coupling=s["coupling"])
    sim = {
        "formulation": s["formulation"],
        "method": s["method"],
        "dt": s["dt"],
        "rtol": s["rtol"],
        "atol": s["atol"],
        "divergence_bound": s["divergence_bound"],
        "requirement": req,
    }
    return setup, req, sim, design
