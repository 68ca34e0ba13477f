"""The generated closed loops of the scenarios: the shipped ones from the manifest, the others built on demand.

A scenario runs the closed loop of (model, generated reference, controller kind, formulation,
digital). The pairs generated ahead of time (``make generate``: every shipped reference with every
shipped controller) are the manifest's. A pair with a codegen kind that is not shipped
(``shipped = False``) is derived, compiled and checked on first use by :func:`scarapid._runtime.build`:
one family per arm, reference and controller with every function of that pair's loops (continuous
and digital, the reference), cached in ``SCARAPID_CACHE`` (else the user cache directory) and
loaded from there by every later process. A reference that is not shipped takes its reference
function from a loop family loaded before, else it is built alone (a design may ask for it before
any loop is resolved). Each family is resolved once per process.

``SCARAPID_ON_DEMAND=1`` builds the shipped pairs and references on demand too: for testing the
on-demand path, and for users who modify ``codegen/`` (the build runs their derivation).
"""

from __future__ import annotations

import os
import threading
from functools import cache, lru_cache
from typing import TYPE_CHECKING

from scarapid import _build
from scarapid._build import manifest
from scarapid._typing import JSONDict
from scarapid.errors import ParameterError
from scarapid.kernels import signature
from scarapid.scenario.custom import trace_of

if TYPE_CHECKING:
    from scarapid._runtime import Family
    from scarapid.model import Arm
    from scarapid.scenario.base import ScenarioContext

#: (model, generated reference, controller kind, formulation, digital)
LoopKey = tuple[str, str, str, str | None, bool]
#: the codegen builder of each arm's families (``module:function`` of the codegen package)
BUILDERS = {"zhang": "models.zhang:spec", "ngamsom": "models.ngamsom:spec"}
#: the environment variable that builds every closed loop on demand, the shipped ones too
ON_DEMAND = "SCARAPID_ON_DEMAND"


def _loops_in(model: str, functions: JSONDict) -> dict[LoopKey, str]:
    """The closed loops among ``functions`` (a model's manifest entries), by key, for the arm ``model``."""
    out: dict[LoopKey, str] = {}
    for name, entry in functions.items():
        cl = entry.get("closed_loop")
        if cl:
            out[(model, cl["reference"], cl["controller"], cl["formulation"], cl.get("digital", False))] = name
    return out


@lru_cache(maxsize=1)
def closed_loops() -> dict[LoopKey, str]:
    """(model, generated reference, controller, formulation, digital) -> rhs name, of the shipped loops."""
    return {k: v for name, m in manifest()["models"].items() for k, v in _loops_in(name, m["functions"]).items()}


def loop_key(sc: ScenarioContext) -> LoopKey:
    """The key of the closed loop a scenario runs: its arm, generated reference, controller kind,
    formulation and whether the controller is digital.

    Parameters
    ----------
    sc : ScenarioContext
        The scenario.
    """
    check_arm(sc)
    c = sc.controller
    return (sc.arm.name, sc.reference.generated_reference, c.generated_controller(sc), getattr(c, "formulation", None),
            c.sample_time_s is not None)


def check_arm(sc: ScenarioContext) -> None:
    """Refuse a Cartesian reference on an arm whose tip it cannot plan (a chain that is not planar 2R).

    Parameters
    ----------
    sc : ScenarioContext
        The scenario.
    """
    if sc.reference.cartesian and not _plans_tip(sc.arm):
        raise ParameterError(f"[reference] kind {sc.reference.kind!r} plans the tip in the plane of a two-link arm; "
                             f"on a chain arm ({sc.arm.n_joints} joints) that is not a planar 2R arm (two rotary "
                             "joints about z, no rotated origins) give the motion in joint space (kind "
                             "'sinusoid', 'hold' with q_rad, or 'quintic' with q_start_rad and q_end_rad)")


def _plans_tip(arm: Arm) -> bool:
    """True when a Cartesian reference can plan the tip of ``arm``: a paper arm, or a planar 2R chain,
    whose tool point's (x, y) the reference plans through the chain's closed-form inverse kinematics."""
    from scarapid.arms.compiled import ChainArm  # (as _origin)

    if arm.name in BUILDERS or arm.name in manifest()["models"]:
        return True
    return isinstance(arm, ChainArm) and arm.ik_kind == "planar_2r"


def shipped(key: LoopKey) -> bool:
    """True when the closed loop ``key`` runs the kernels generated ahead of time (not built on demand).

    Parameters
    ----------
    key : tuple
        (model, generated reference, controller kind, formulation, digital).
    """
    return not forced() and key in closed_loops()


def forced() -> bool:
    """True when ``SCARAPID_ON_DEMAND`` asks for every closed loop to be built on demand."""
    return os.environ.get(ON_DEMAND, "") not in ("", "0")


def closed_loop(key: LoopKey) -> str:
    """The rhs of the closed loop ``key``: the manifest's when shipped, else its family's, built on demand.

    Parameters
    ----------
    key : tuple
        (model, generated reference, controller kind, formulation, digital).

    Raises
    ------
    BuildError
        The loop must be built and there is no C++ compiler (the message names ``CC``), or the build
        fails its check; nothing is cached.
    MissingDependencyError
        The loop must be built and CasADi (the ``codegen`` extra) is not installed.
    ParameterError
        The codegen package has no such reference or controller, or that pair has no such loop.
    """
    if shipped(key):
        return closed_loops()[key]
    model, reference, controller, formulation, digital = key
    with _LOCK:
        loops = _family(model, reference, controller)[1]
    if key not in loops:
        have = ", ".join(f"formulation {f}, {'digital' if d else 'continuous'}" for *_, f, d in loops)
        raise ParameterError(f"no generated closed loop for reference {reference!r} with controller {controller!r} "
                             f"(formulation {formulation}, {'digital' if digital else 'continuous'}); it has: {have}")
    return loops[key]


def reference_function(model: str, reference: str) -> str:
    """The generated function of the planned motion ``reference`` on ``model``: shipped, else built on demand.

    Parameters
    ----------
    model : str
        The arm's model name.
    reference : str
        The generated reference (a reference kind's ``generated_reference``).
    """
    name = f"{model}_{reference}_reference"
    if not forced() and model in manifest()["models"] and name in manifest()["models"][model]["functions"]:
        return name
    with _LOCK:
        loaded = _REFERENCES.get((model, reference))  # a loop's family holds its reference too
        return loaded if loaded is not None else _reference_family(model, reference)


def closed_loop_entry(rhs: str) -> JSONDict:
    """The description of a closed loop (state layout, companion functions): the manifest's, or its family's.

    Parameters
    ----------
    rhs : str
        Name of a generated closed loop (shipped, or of a family loaded in this process).
    """
    model = signature(rhs).model
    entry: JSONDict = _build.models()[model]["functions"][rhs]["closed_loop"]
    return entry


def on_demand(rhs: str) -> JSONDict | None:
    """The build report of the family that holds the closed loop ``rhs`` (None: a shipped loop).

    Parameters
    ----------
    rhs : str
        Name of a generated closed loop.
    """
    return _REPORTS.get(signature(rhs).model)


def code_digest(rhs: str) -> str:
    """The identity of the compiled code the closed loop ``rhs`` runs.

    The generated code's manifest digest for a shipped loop; for one built on demand, that digest,
    ``+`` and the family's cache key (which hashes the codegen and engine sources, the version and the
    compiler with its flags).

    Parameters
    ----------
    rhs : str
        Name of a generated closed loop.
    """
    model = signature(rhs).model
    if model in manifest()["models"]:
        return _build.DIGEST
    report = _REPORTS.get(model)
    identity = model if report is None else report["cache_key"]  # (a family loaded by other means: its prefix)
    return f"{_build.DIGEST}+{identity}"


#: the reports of the families this module built or loaded, by their model name (``rt_<key12>``)
_REPORTS: dict[str, JSONDict] = {}
#: the reference functions of the families loaded so far, by (model, generated reference): a scenario
#: resolves its loop before it plans, so its reference needs no family of its own
_REFERENCES: dict[tuple[str, str], str] = {}
#: one resolution at a time (threads of one process would otherwise load one family twice)
_LOCK = threading.Lock()


def _origin(model: str) -> tuple[str, JSONDict]:
    """The codegen builder of ``model``'s closed loops and its options besides the loops: a paper arm's
    module, or the chain's template for an arm loaded by :func:`scarapid.load_arm`."""
    from scarapid.arms.compiled import BUILDER, chain_template  # (as _load: only for a loop that is not shipped)

    if model in BUILDERS:
        return BUILDERS[model], {"arm_functions": False}
    template = chain_template(model)
    if template is None:
        raise ParameterError(f"[arm] model {model!r} has no closed loops to build on demand; those of "
                             f"{', '.join(BUILDERS)} and of chain arms (scarapid.load_arm) do")
    return BUILDER, {"chain": template}


def _load(family: Family) -> str:
    """Build or load ``family``; the model name of its functions."""
    from scarapid import _runtime  # the compiler and the cache: only for a loop that is not shipped

    report = _runtime.build(family)
    model = "rt_" + str(report["cache_key"])[:12]
    _REPORTS[model] = report
    return model


@cache
def _family(model: str, reference: str, controller: str) -> tuple[JSONDict, dict[LoopKey, str]]:
    """The family of every loop of (reference, controller) on ``model``: its build report and its loops."""
    from scarapid._runtime import Family

    builder, options = _origin(model)
    if controller.startswith("custom_"):  # a law of the user's: its trace is part of the derivation's inputs
        options = {**options, "custom": trace_of(controller)}
    name = _load(Family(builder, {"loops": [[reference, controller]], **options}))
    functions = _build.models()[name]["functions"]
    if f"{name}_{reference}_reference" in functions:
        _REFERENCES.setdefault((model, reference), f"{name}_{reference}_reference")
    return _REPORTS[name], _loops_in(model, functions)


@cache
def _reference_family(model: str, reference: str) -> str:
    """The reference function of ``reference`` on ``model``, built alone (its loop with no control derived)."""
    from scarapid._runtime import Family

    builder, options = _origin(model)
    family = Family(builder, {"loops": [[reference, "none"]], **options}, (f"{reference}_reference",))
    return f"{_load(family)}_{reference}_reference"
