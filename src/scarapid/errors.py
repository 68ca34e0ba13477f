"""One error model for scarapid.

Every error a user can cause is a :class:`ScarapidError`; each subclass also
derives from the matching built-in so ``except ValueError`` keeps working.
Messages name the offending value and what would be valid.
"""


class ScarapidError(Exception):
    """Base class of every error scarapid raises on purpose."""


class ParameterError(ScarapidError, ValueError):
    """An argument has the wrong name, shape, dtype or value."""


class WorkspaceError(ScarapidError, ValueError):
    """A Cartesian target lies outside the arm's annular workspace."""


class SingularityError(ScarapidError, ValueError):
    """A configuration where the Jacobian loses rank (arm stretched or folded)."""


class TrajectoryError(ScarapidError, ValueError):
    """Invalid trajectory timing, or a path that leaves the workspace."""


class IntegrationError(ScarapidError, RuntimeError):
    """A simulation diverged, ran out of steps, or its step size underflowed."""


class DesignError(ScarapidError, ValueError):
    """A controller design has no valid solution.

    A controller design has no valid solution (e.g. no stabilising Riccati solution).
    """


class StaleBuildError(ScarapidError, ImportError):
    """The compiled extension does not match the shipped generated/ manifest."""


class MissingDependencyError(ScarapidError, ImportError):
    """An optional package a feature needs is not installed.

    An optional package a feature needs is not installed (the message names it and its extra).
    """


class BuildError(ScarapidError, RuntimeError):
    """A family could not be built at run time.

    No C++ compiler (the message names ``CC``), a failed compile (with the compiler's last lines), or a
    module that disagrees with CasADi; nothing enters the cache then.
    """
