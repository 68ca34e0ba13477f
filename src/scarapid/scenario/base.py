"""The component families of a scenario: one base class each, whose docstrings state the contract once.

A component is a frozen dataclass whose fields are its TOML keys (see :mod:`scarapid.config`).
The sections with several kinds (``[reference]``, ``[payload]``, ``[disturbance]``,
``[controller]``) each have a base class here: a kind is a subclass that sets ``kind``, and
defining it registers it with its family (:meth:`Family.kinds`), so a new kind is one class in
its family's module. The kinds implement the base's abstract methods; their docstrings are the
base's (``inspect.getdoc`` and the API docs inherit them).

Each component contributes named entries to the parameter vector of the generated closed loop
(``params``), and the disturbance and the reference contribute the times where the integrator
must restart. What a component may ask of the scenario it belongs to is :class:`ScenarioContext`
(or only :class:`HasArm`, for what a design's probe has before the controller exists).
"""

from __future__ import annotations

import dataclasses
from abc import ABC, abstractmethod
from collections.abc import Mapping
from types import MappingProxyType
from typing import TYPE_CHECKING, Any, ClassVar, Protocol, cast

from scarapid._typing import FloatArray
from scarapid.errors import ParameterError
from scarapid.model import Arm

if TYPE_CHECKING:
    from dataclasses import Field
    from typing import Self

    from scarapid.design.operating_set import RiccatiDesign
    from scarapid.design.robust import RobustDesign
    from scarapid.scenario.arm import ArmSpec


class HasArm(Protocol):
    """What a reference or a payload may ask of the scenario it belongs to: its arm (all a design's probe has)."""

    @property
    def arm(self) -> Arm:
        """The arm of the scenario (parameters validated)."""


class ScenarioContext(HasArm, Protocol):
    """What a component may ask of the scenario it belongs to (:class:`scarapid.Scenario` is one)."""

    @property
    def arm_spec(self) -> ArmSpec:
        """The ``[arm]`` section."""

    @property
    def reference(self) -> Reference:
        """The ``[reference]`` section."""

    @property
    def payload(self) -> Payload:
        """The ``[payload]`` section."""

    @property
    def controller(self) -> Controller:
        """The ``[controller]`` section."""

    def joint_inertia(self, payload_kg: float | None = None) -> FloatArray:
        """Diagonal of the mass matrix at the reference's start pose, kg*m^2.

        Parameters
        ----------
        payload_kg : float, optional
            Tip mass, kg (default: the scenario's).
        """

    def joint_damping(self) -> FloatArray:
        """Viscous joint damping C_i of the arm, N*m*s/rad."""

    def riccati_design(self, rho: float, eta: float) -> RiccatiDesign:
        """Ngamsom's Riccati design on the scenario's operating set.

        Parameters
        ----------
        rho : float
            Design weight rho > 0.
        eta : float
            Gain multiplier eta >= 1.
        """

    def robust_design(self, rho_range: tuple[float, float], eta_range: tuple[float, float], n: int) -> RobustDesign:
        """The Riccati design with the largest sampled-LMI decay rate over (rho, eta), with its certificate.

        Parameters
        ----------
        rho_range, eta_range : (float, float)
            The search domain.
        n : int
            Grid values along each axis.
        """


def per_joint(sc: HasArm | int, comp: object, name: str) -> Any:  # (a tuple, or None for an absent key)
    """The per-joint key ``name`` of the component ``comp``, one value per joint of the scenario's arm.

    A value of the arm's length is itself; the key's default, when all its entries are equal (no
    friction, no offset, a shared gain), stands for that value at every joint; any other length is
    refused naming the key and the joints.

    Parameters
    ----------
    sc : HasArm or int
        The scenario (or the joint count).
    comp : dataclass instance
        The section (a reference, controller, ... kind).
    name : str
        The key.
    """
    value = getattr(comp, name)
    n = sc if isinstance(sc, int) else sc.arm.n_joints
    if value is None or len(value) == n:
        return value
    default = next((f.default for f in dataclasses.fields(cast("Any", comp)) if f.name == name), None)
    if value == default and isinstance(default, tuple) and len(set(default)) == 1:
        return default[:1] * n
    section = getattr(comp, "section", "")
    names = "" if isinstance(sc, int) else f" ({', '.join(sc.arm.joint_names)})"
    raise ParameterError(f"[{section}] {name}: {len(value)} value(s) given; the arm has {n} joints{names}, "
                         "one value each")


class Family(ABC):
    """A section with several kinds: the base class of its kinds, which registers them by ``kind``.

    A direct subclass that sets ``section`` is a family (it gets a registry of its own); a
    subclass of a family that sets ``kind`` is a kind of it and is registered on definition,
    in the order the kinds are defined (the order of error messages and of the format table).
    A subclass that sets neither (a mixin of shared keys) is not registered.
    """

    #: the scenario section the family fills
    section: ClassVar[str]
    #: the kind of the section when the table gives none (None: ``kind`` is required)
    default_kind: ClassVar[str | None] = None
    #: the value of ``kind`` that selects a class
    kind: ClassVar[str]
    _registry: ClassVar[dict[str, type[Any]]]

    if TYPE_CHECKING:  # every kind is a dataclass (what config.build and config.fields_of take)
        __dataclass_fields__: ClassVar[dict[str, Field[Any]]]

    def __init_subclass__(cls, **kwargs: Any) -> None:
        super().__init_subclass__(**kwargs)
        if "section" in cls.__dict__:
            cls._registry = {}
        elif "kind" in cls.__dict__:
            if cls.kind in cls._registry:
                raise TypeError(f"[{cls.section}] kind {cls.kind!r} is defined twice")
            cls._registry[cls.kind] = cls

    @classmethod
    def kinds(cls) -> Mapping[str, type[Self]]:
        """The kinds of the family by name, in the order they are defined."""
        return cast("Mapping[str, type[Self]]", MappingProxyType(cls._registry))


class Reference(Family):
    """``[reference]``: the planned motion q_d(t) the controller tracks.

    A kind names the generated reference it runs on (``generated_reference``, the manifest's
    closed-loop ``reference``: the closed loop is chosen by model, generated reference and
    controller) and says whether it is a Cartesian move (``cartesian``: the tip error e(t_f)
    and the cost J apply). Both are class constants of a kind, or properties of one whose keys
    choose between joint and tip space (:class:`scarapid.scenario.reference.Planned`).
    """

    section: ClassVar[str] = "reference"

    if TYPE_CHECKING:  # class constants of most kinds (read-only, so that a kind may make them properties)

        @property
        def generated_reference(self) -> str:
            """The generated reference of the closed loops this kind runs on."""
            ...

        @property
        def cartesian(self) -> bool:
            """True for a Cartesian move (judged by the tip error e(t_f) and J)."""
            ...

    @abstractmethod
    def params(self, sc: HasArm) -> dict[str, float]:
        """The reference's entries of the closed loop's parameter vector, by name.

        Parameters
        ----------
        sc : HasArm
            The scenario the component belongs to.
        """

    @abstractmethod
    def kinks(self, sc: HasArm) -> list[float]:
        """Times where the reference is not smooth (the integrator restarts there), s.

        Parameters
        ----------
        sc : HasArm
            The scenario the component belongs to.
        """

    @abstractmethod
    def horizon(self) -> float | None:
        """The natural end time of the reference, s (None: none, give simulation.t_end)."""

    @abstractmethod
    def design_window(self, t_end: float) -> tuple[float, float]:
        """The time window of the operating set of a Riccati design, s.

        Parameters
        ----------
        t_end : float
            Horizon of the run, s.
        """


class Payload(Family):
    """``[payload]``: the tip mass m_p(t) = a + b sin(omega t + phi) and its inertia I_p = I_p + factor m_p(t)."""

    section: ClassVar[str] = "payload"
    default_kind: ClassVar[str | None] = "constant"

    @abstractmethod
    def law(self, sc: HasArm) -> tuple[float, float, float, float]:
        """(a, b, omega, phi) of m_p(t) = a + b sin(omega t + phi).

        Parameters
        ----------
        sc : HasArm
            The scenario the component belongs to.
        """

    @abstractmethod
    def inertia(self, sc: HasArm) -> tuple[float, float]:
        """(I_p in kg*m^2, factor in m^2) of I_p = I_p + factor m_p(t).

        Parameters
        ----------
        sc : HasArm
            The scenario the component belongs to.
        """

    @abstractmethod
    def mass_range(self, sc: HasArm) -> tuple[float, float]:
        """Smallest and largest payload mass over time, kg.

        Parameters
        ----------
        sc : HasArm
            The scenario the component belongs to.
        """

    def params(self, sc: HasArm) -> dict[str, float]:
        """The payload's entries of the closed loop's parameter vector, by name.

        Parameters
        ----------
        sc : HasArm
            The scenario the component belongs to.
        """
        a, b, w, phi = self.law(sc)
        inertia = self.inertia(sc)
        return {"mp_mean": a, "mp_amp": b, "mp_w": w, "mp_phi": phi, "Ip_offset": inertia[0], "Ip_factor": inertia[1]}


class Disturbance(Family):
    """``[disturbance]``: the joint disturbance torque T_d(t), piecewise constant between switches.

    Every switch is an integrator breakpoint (a restart).
    """

    section: ClassVar[str] = "disturbance"
    default_kind: ClassVar[str | None] = "none"

    @abstractmethod
    def schedule(self, t_end: float, n: int = 2) -> tuple[FloatArray, FloatArray]:
        """Switch times (s) inside (0, t_end) and the torque (N*m) on each segment, (segments, n).

        Parameters
        ----------
        t_end : float
            Horizon of the run, s.
        n : int
            The arm's joint count.
        """

    def n_switches(self, t_end: float) -> int:
        """An upper bound on the switches inside (0, t_end), counted before any is built.

        Parameters
        ----------
        t_end : float
            Horizon of the run, s.
        """
        return 0

    def switch_key(self) -> str:
        """The key that sets how often the disturbance switches (for messages)."""
        return f"[{self.section}]"


class Controller(Family):
    """``[controller]``: the control law T_c, continuous or digital (``sample_time_s``).

    Every kind has the sampling keys (:class:`scarapid.scenario.controller.Sampling`): absent
    ``sample_time_s`` means a continuous controller. The state layout of the closed loop a kind
    runs in is the manifest's (``scarapid.scenario.loops.closed_loop_entry(rhs)["state"]``).
    """

    section: ClassVar[str] = "controller"
    default_kind: ClassVar[str | None] = "none"

    if TYPE_CHECKING:  # a key of every kind (Sampling's), read by the scenario and the plant

        @property
        def sample_time_s(self) -> float | None: ...

    @abstractmethod
    def params(self, sc: ScenarioContext) -> dict[str, float]:
        """The controller's entries of the closed loop's parameter vector, by name.

        Parameters
        ----------
        sc : ScenarioContext
            The scenario the component belongs to.
        """

    def generated_controller(self, sc: ScenarioContext) -> str:
        """The codegen controller whose closed loops the scenario runs: the kind's own name, or for a
        law of the user's its trace's id (``custom_<digest>``).

        Parameters
        ----------
        sc : ScenarioContext
            The scenario the component belongs to.
        """
        return str(self.kind)

    @abstractmethod
    def digital_params(self, sc: ScenarioContext) -> dict[str, float]:
        """The digital controller's entries of the parameter vector (empty for a continuous one).

        Parameters
        ----------
        sc : ScenarioContext
            The scenario the component belongs to.
        """

    @abstractmethod
    def check_sampling(self) -> None:
        """Refuse the digital keys on a continuous controller."""
