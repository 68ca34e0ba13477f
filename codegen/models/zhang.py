"""Zhang's Adept 550 (SPEC §4): the arm in absolute angles beta, uniform rods.

Presets: ``physical`` (I = m L^2/12, no gravity; the default) and ``paper``
(the paper's 7/12 coefficient, i.e. I = m L^2/3, and in-plane gravity 9.81).
Link lengths are Adept's public data; masses are assumptions (SPEC §4).

Besides the arm functions, ``build()`` emits the scenario closed loops
(:mod:`codegen.models.closed_loop`) in absolute angles; Zhang's own design is
the drive-level PID (formulations I and II) on the LSPB reference.
"""

from __future__ import annotations

from functools import partial

from . import arm
from .closed_loop import closed_loop_functions, loop_params, reference_input_steps
from .spec import Derived, ModelSpec

L1, L2 = 0.300, 0.250
M1, M2, M3 = 10.0, 5.0, 2.0  # assumed: the paper prints no masses

def _preset(rod_factor: float, g: float) -> dict[str, float]:
    return {
        "L1": L1, "L2": L2, "Lc1": L1 / 2, "Lc2": L2 / 2, "m1": M1, "m2": M2,
        "I1": rod_factor * M1 * L1**2, "I2": rod_factor * M2 * L2**2,
        "m_p": M3, "I_p": 0.0, "C1": 0.0, "C2": 0.0, "g_plane": g,
    }


COORDINATES = (("beta1", "rad"), ("beta2", "rad"))


def build(name: str = "zhang", loops=None, arm_functions: bool = True, custom=None):
    """Every function of the model, with C names that start with ``name`` (a family built at run time
    derives the same functions under its own prefix); ``loops``: the closed loops' (reference,
    controller) pairs (default: the shipped ones); ``arm_functions`` False: the closed loops and their
    references only (a scenario's loop built on demand); ``custom``: the trace of a user's law in ``loops``."""
    absolute = arm.TwoLinkArm("absolute")
    return (
        (arm.arm_functions(name, absolute, with_jv=True) if arm_functions else [])
        + closed_loop_functions(name, absolute, tuple(c for c, _ in COORDINATES), loops, custom)
    )


def _rods(factor: float, name: str) -> tuple[Derived, ...]:
    """Uniform rods: L_ci = L_i / 2 and I_i = factor m_i L_i^2 unless given."""
    return tuple(
        d
        for i in (1, 2)
        for d in (
            Derived(f"Lc{i}", 0.5, (f"L{i}",), "centre of mass at mid-link"),
            Derived(f"I{i}", factor, (f"m{i}", f"L{i}", f"L{i}"), f"uniform rod, {name}"),
        )
    )


def export_steps(name: str, controllers) -> list:
    """The digital controller steps of ``controllers`` on a reference given as an input, in the
    model's absolute angles (for ``scarapid export``: not part of the model's C)."""
    return reference_input_steps(name, arm.TwoLinkArm("absolute"), tuple(c for c, _ in COORDINATES), controllers)


def spec(name: str = "zhang", loops=None, arm_functions: bool = True, custom=None) -> ModelSpec:
    """The model under the C prefix ``name`` (``MODEL`` is ``spec()``), with the closed loops of
    ``loops``: (reference, controller) name pairs (default: the shipped ones); ``arm_functions`` and
    ``custom`` as :func:`build`."""
    return ModelSpec(
        name=name,
        doc="Adept 550 two-link arm, absolute link angles beta (Zhang 2010)",
        source=__file__,
        angles="absolute",
        coordinates=COORDINATES,
        params=arm.PARAMS,
        presets={"physical": _preset(1.0 / 12.0, 0.0), "paper": _preset(1.0 / 3.0, 9.81)},
        derived={
            "physical": _rods(1.0 / 12.0, "I = m L^2 / 12"),
            "paper": _rods(1.0 / 3.0, "the paper's 7/12 coefficient, I = m L^2 / 3"),
        },
        build=partial(build, name, loops, arm_functions, custom),
        reference_input_steps=partial(export_steps, name),
        extra_params=loop_params(loops, custom=custom),
    )


MODEL = spec()
