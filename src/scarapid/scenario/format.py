"""The scenario file format: its sections in order, the strict loading of one section, and its table.

Sections and kinds:

- ``[arm]``: ``model`` and ``convention`` and any declared parameter by name;
- ``[reference]``: ``lspb`` (a Cartesian straight move), ``sinusoid`` (joint
  space), ``hold`` (a pose held still), and the piecewise polynomials ``quintic``,
  ``scurve``, ``path`` and ``adept_cycle`` (joint or tip space);
- ``[controller]``: ``pid`` (full 2 x 6 gain, per-joint gains or a design),
  ``drive_pid`` (Zhang's drive-level PID), ``smc`` (sliding mode), ``ctc``
  (computed torque), ``none``, ``pid_ff`` (``pid`` plus a model feed-forward);
- ``[payload]``: ``constant`` or ``sinusoid``;
- ``[disturbance]``: ``none``, ``constant`` or ``square``;
- ``[actuator]``, ``[friction]``, ``[sensor]``: the plant around the control law;
- ``[initial]``: the initial state (default: on the reference);
- ``[simulation]``: integration options and the horizon;
- ``[requirement]``: the criteria a run is judged by;
- ``[uncertainty]``: the operating set of designs and certificates (runs ignore it).

A section with several kinds is a :class:`~scarapid.scenario.base.Family`: its kinds are the
classes registered with it, in the order they are defined.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import TYPE_CHECKING, Any, TypeAlias, cast

from scarapid import config
from scarapid.errors import ParameterError
from scarapid.scenario import controller, disturbance, payload, reference  # noqa: F401 - their kinds register
from scarapid.scenario.arm import ArmSpec
from scarapid.scenario.base import Controller, Disturbance, Family, Payload, Reference
from scarapid.scenario.options import Initial, Requirement, Simulation
from scarapid.scenario.plant import Actuator, Friction, Sensor
from scarapid.scenario.uncertainty import Uncertainty

if TYPE_CHECKING:
    from dataclasses import Field

    from _typeshed import DataclassInstance

#: the component of any section
Component: TypeAlias = (
    ArmSpec | Reference | Controller | Payload | Disturbance | Actuator | Friction | Sensor | Initial | Simulation
    | Requirement | Uncertainty
)

#: the sections of a scenario file, in order, with the component class (or family) each holds
SECTIONS: dict[str, type[Component]] = {
    "arm": ArmSpec,
    "reference": Reference,
    "controller": Controller,
    "payload": Payload,
    "disturbance": Disturbance,
    "actuator": Actuator,
    "friction": Friction,
    "sensor": Sensor,
    "initial": Initial,
    "simulation": Simulation,
    "requirement": Requirement,
    "uncertainty": Uncertainty,
}
#: default kinds of the sections with several kinds
DEFAULT_KINDS: dict[str, str] = {
    s: cls.default_kind for s, cls in SECTIONS.items() if issubclass(cls, Family) and cls.default_kind is not None
}


def section_from_table(section: str, table: object) -> Component:
    """The component of one section from its TOML table, strictly.

    Parameters
    ----------
    section : str
        The section's name (a key of :data:`SECTIONS`).
    table : mapping
        The section's keys and values (``kind`` picks the kind of a family).

    Raises
    ------
    ParameterError
        For a table that is not a mapping, an unknown kind, key or value.
    """
    cls = SECTIONS[section]
    if not isinstance(table, Mapping):
        raise ParameterError(f"[{section}] must be a table, got {table!r}")
    table = dict(table)
    if cls is ArmSpec:
        return ArmSpec.from_table(table)
    if issubclass(cls, Family):
        kinds = cls.kinds()
        kind = table.get("kind", cls.default_kind)
        if kind is None:
            raise ParameterError(f"[{section}] needs kind, one of {tuple(kinds)}")
        if kind not in kinds:
            raise ParameterError(f"[{section}] kind must be one of {tuple(kinds)}, got {kind!r}")
        return config.build(kinds[kind], table, f"[{section}]", skip=("kind",))
    return cast("Component", config.build(cast("type[DataclassInstance]", cls), table, f"[{section}]"))


def format_table() -> str:
    """The scenario file format as a markdown table: every section, kind and key with its unit and default."""

    def row(section: str, kind: str, name: str, hint: object, f: Field[Any]) -> str:
        default = "required" if f.default is config._MISSING else ("absent" if f.default is None else f.default)
        if isinstance(default, tuple):
            default = list(config._plain(default))
        meta = f.metadata
        choices = f" ({', '.join(map(str, meta['choices']))})" if meta.get("choices") else ""
        typ = config._describe(hint).replace("a list of 2 numbers", "2 numbers")
        typ = typ.replace("a list of numbers, one per joint", "n numbers (one per joint)")
        typ = typ.replace("an n x 3n matrix (a list of n lists of 3n numbers, n joints)", "n x 3n numbers")
        typ = typ.replace("a number", "number").replace("an integer", "integer").replace("a string", "string")
        unit, doc = meta.get("unit") or "-", meta.get("doc", "")
        return f"| `[{section}]` | {kind} | `{name}` | {typ} | {unit} | {default} | {doc}{choices} |"

    lines = [
        "| section | kind | key | value | unit | default | meaning |",
        "|---|---|---|---|---|---|---|",
        "| `[arm]` | - | `model` | a string | - | zhang "
        "| zhang (absolute link angles) or ngamsom (relative joint angles) |",
        "| `[arm]` | - | `convention` | a string | - | the model's first "
        "| a preset of the model (zhang: physical, paper) |",
        "| `[arm]` | - | any declared parameter | a number | SI (`scarapid info`) | the convention's "
        "| L1, L2, Lc1, Lc2, m1, m2, I1, I2, m_p, I_p, C1, C2, g_plane |",
    ]
    for section, cls in SECTIONS.items():
        if cls is ArmSpec:
            continue
        # (as DataclassInstance: mypy takes no dataclass's class for the Hashable argument of the cached fields_of)
        kinds: list[tuple[str, type[DataclassInstance]]] = (
            list(cls.kinds().items()) if issubclass(cls, Family) else [("-", cast("type[DataclassInstance]", cls))]
        )
        per_kind = [config.fields_of(k) for _, k in kinds]
        kinds_of = dict(kinds)
        # keys every kind shares (one base class) are listed once
        common = [
            n
            for n, (_, f) in per_kind[0].items()
            if len(kinds) > 1 and all(n in fs and fs[n][1].metadata == f.metadata for fs in per_kind[1:])
        ]
        for name in common:
            lines.append(row(section, "every kind", name, *per_kind[0][name]))
        for (kind, k), fields in zip(kinds, per_kind):
            own = {n: v for n, v in fields.items() if n not in common}
            # a kind built on another kind (pid_ff on pid) lists the keys it shares with that one as one row
            base = next((b for b, bk in reversed(kinds) if bk is not k and issubclass(k, bk)), None)
            if base is not None:
                shared = config.fields_of(kinds_of[base])
                own = {n: v for n, v in own.items() if n not in shared}
                lines.append(f"| `[{section}]` | {kind} | every key of {base} | - | - | - | as kind = {base!r} |")
            if not own and base is None:
                lines.append(f"| `[{section}]` | {kind} | - | - | - | - | {cast(str, k.__doc__).splitlines()[0]} |")
            for name, (hint, f) in own.items():
                lines.append(row(section, kind, name, hint, f))
    return "\n".join(lines) + "\n"
