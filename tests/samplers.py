"""Random inputs for every generated function, for the agreement tests.

Each generated function needs a sampler here (the agreement test fails for
one without), so nothing the build emits escapes comparison with CasADi.
A sampler returns, for n points, one (n, size) array per input.
"""

from __future__ import annotations

from functools import cache

import numpy as np

import scarapid
from codegen.models import arm
from scarapid.scenario.loops import closed_loop_entry, closed_loops

ARM_NAMES = arm.NAMES


def arm_params(rng, model: str, n: int) -> np.ndarray:
    """Physically valid parameter vectors around the model's preset (+-50 %)."""
    base = scarapid.model(model).p[0]
    scale = rng.uniform(0.5, 1.5, size=(n, base.size))
    p = base * scale
    names = list(ARM_NAMES)
    # presets with zero payload, damping or gravity still get exercised
    for k, hi in (("m_p", 3.0), ("I_p", 0.02), ("C1", 0.5), ("C2", 0.5), ("g_plane", 9.81)):
        p[:, names.index(k)] = rng.uniform(0.0, hi, size=n)
    for i in (1, 2):  # centre of mass inside the link
        L = p[:, names.index(f"L{i}")]
        p[:, names.index(f"Lc{i}")] = L * rng.uniform(0.05, 0.95, size=n)
    return p


def _reachable(rng, model: str, p: np.ndarray) -> np.ndarray:
    """Tip positions reachable with parameters p (from FK of random joints)."""
    q = rng.uniform(-np.pi, np.pi, size=(p.shape[0], 2))
    q[:, 1] = np.sign(q[:, 1] + 1e-3) * rng.uniform(0.2, np.pi - 0.2, size=p.shape[0])
    if model == "zhang":  # absolute angles: beta2 = beta1 + relative elbow
        q[:, 1] = q[:, 0] + q[:, 1]
    return scarapid.evaluate(f"{model}_fk", q, p)[0]


def _draw(rng, sig, n, p, special, default):
    """One (n, size) array per input: ``p``, the ``special`` ones by name, the rest uniform in ``default``."""
    out = []
    for name, shape in sig.inputs:
        size = shape[0] * shape[1]
        if name == "p":
            out.append(p)
        elif name in special:
            out.append(special[name](size))
        else:  # velocities, accelerations, torques, time, errors
            out.append(rng.uniform(*default, size=(n, size)))
    return out


def _angles_then_rates(rng, n):
    """States whose first two entries are angles (whole turns) and the rest rates."""

    def draw(size):
        v = rng.uniform(-3, 3, size=(n, size))
        v[:, :2] = rng.uniform(-np.pi, np.pi, size=(n, 2))
        return v

    return draw


def arm_sampler(rng, sig, n):
    p = arm_params(rng, sig.model, n)
    special = {
        "pos": lambda size: _reachable(rng, sig.model, p),
        "branch": lambda size: rng.choice([-1.0, 1.0], size=(n, 1)),
        "q": lambda size: rng.uniform(-np.pi, np.pi, size=(n, size)),
        "x": _angles_then_rates(rng, n),
    }
    return _draw(rng, sig, n, p, special, (-3, 3))


#: ranges of the extra parameters of the Ngamsom closed loops (payload law, gains, sliding mode)
NGAMSOM_EXTRA = {"k_mp": (0.0, 2.0), "c_p": (0.0, 0.01), "mp_hat": (0.0, 3.0), "phi": (0.01, 0.5),
                 "lam1": (1.0, 20.0), "lam2": (1.0, 20.0), "ksm1": (0.0, 50.0), "ksm2": (0.0, 50.0)}


def ngamsom_sampler(rng, sig, n):
    """Error dynamics and closed loops: arm parameters as for the arm, extras by name, gains of either sign."""
    names = list(sig.params)
    p = np.empty((n, len(names)))
    p[:, :13] = arm_params(rng, "ngamsom", n)
    for j, name in enumerate(names[13:], start=13):
        lo, hi = NGAMSOM_EXTRA.get(name, (-300.0, 300.0))  # PID/CTC gains
        p[:, j] = rng.uniform(lo, hi, n)
    special = {
        "t": lambda size: rng.uniform(0.0, 2 * np.pi, (n, 1)),
        "mp": lambda size: rng.uniform(0.0, 4.2, (n, 1)),
        "u": lambda size: rng.uniform(-5.0, 5.0, (n, size)),
    }
    return _draw(rng, sig, n, p, special, (-1.0, 1.0))


#: ranges of the scenario closed loops' parameters, by name (the rest: see ``scenario_sampler``)
SCENARIO_RANGES = {
    "mp_mean": (0.0, 3.0), "mp_amp": (-1.0, 1.0), "mp_w": (0.0, 3.0), "mp_phi": (-np.pi, np.pi),
    "Ip_offset": (0.0, 0.02), "Ip_factor": (0.0, 0.01),
    "r_off1": (-1.0, 1.0), "r_off2": (0.5, 2.0), "r_amp1": (-1.0, 1.0), "r_amp2": (-0.4, 0.4),
    "r_w1": (0.0, 3.0), "r_w2": (0.0, 3.0), "r_phi1": (-np.pi, np.pi), "r_phi2": (-np.pi, np.pi),
    "est_exact": (0.0, 1.0), "mp_hat": (0.0, 3.0), "lam1": (1.0, 20.0), "lam2": (1.0, 20.0),
    "ksm1": (0.0, 50.0), "ksm2": (0.0, 50.0), "phi": (0.01, 0.5),
    "J_m": (0.0, 0.01), "r": (0.02, 0.2), "B_m1": (0.0, 0.5), "B_m2": (0.0, 0.5),
    "KP1": (1.0, 20.0), "KP2": (1.0, 20.0), "KI1": (1.0, 100.0), "KI2": (1.0, 100.0),
    "KD1": (0.05, 1.0), "KD2": (0.05, 1.0), "coupling": (0.0, 1.0),
    "tau_lim1": (0.0, 20.0), "tau_lim2": (0.0, 20.0), "aw_gain": (0.0, 10.0),
    "Fc1": (0.0, 2.0), "Fc2": (0.0, 2.0), "Fs1": (0.0, 1.0), "Fs2": (0.0, 1.0), "v_s": (0.05, 1.0),
    "eps_f": (1e-3, 0.1), "Ts": (1e-4, 1e-2), "Tf": (0.0, 0.01), "sigma_n": (0.0, 1e-3),
    "rate_lim1": (0.0, 1000.0), "rate_lim2": (0.0, 1000.0),
}
#: parameters that take one of a few values
SCENARIO_CHOICES = {"aw_mode": (0.0, 1.0, 2.0), "delay": (0.0, 1.0), "disc": (0.0, 1.0, 2.0),
                    "enc1": (0.0, 4096.0), "enc2": (0.0, 1024.0)}


@cache
def _loop_of() -> dict[str, str]:
    """Generated function -> the closed loop it belongs to (the loop itself, or a companion the manifest names)."""
    out = {}
    for rhs in closed_loops().values():
        out[rhs] = rhs
        cl = closed_loop_entry(rhs)
        for companion in ("jac_x", "outputs", "jump", "step", "tracking_state"):
            if cl.get(companion):
                out[cl[companion]] = rhs
    return out


def state_layout(name: str) -> str | None:
    """The manifest's state layout of the closed loop a generated function belongs to (None: none)."""
    rhs = _loop_of().get(name)
    return None if rhs is None else closed_loop_entry(rhs)["state"]


def scenario_sampler(rng, sig, n):
    """Scenario closed loops and references: arm, payload law, reference and controller parameters.

    The LSPB path is the Zhang preset's straight move (inside both arms' workspaces,
    away from the base) with its end points shifted by up to 20 mm; states are
    moderate tracking errors or joint states of whole turns.
    """
    names = list(sig.params)
    arm = dict(zip(ARM_NAMES, arm_params(rng, sig.model, n).T))
    path = {"x_o": 0.42, "y_o": 0.254, "x_f": 0.127, "y_f": 0.254}
    p = np.empty((n, len(names)))
    for j, name in enumerate(names):
        if name in arm:
            p[:, j] = arm[name]
        elif name in path:
            p[:, j] = path[name] + rng.uniform(-0.02, 0.02, n)
        elif name in SCENARIO_RANGES:
            p[:, j] = rng.uniform(*SCENARIO_RANGES[name], n)
        elif name in SCENARIO_CHOICES:
            p[:, j] = rng.choice(SCENARIO_CHOICES[name], n)
        elif name == "t_f":
            p[:, j] = rng.uniform(0.5, 2.0, n)
        elif name == "t_b":
            p[:, j] = p[:, names.index("t_f")] * rng.uniform(0.1, 0.5, n)
        elif name == "branch":
            p[:, j] = rng.choice([-1.0, 1.0], n)
        else:  # PID and computed-torque gains of either sign
            p[:, j] = rng.uniform(-300.0, 300.0, n)
    for i in (1, 2):  # the arm must reach the path: stretch L1, L2 to the Zhang geometry or beyond
        if f"L{i}" in names:
            j = names.index(f"L{i}")
            p[:, j] = (0.300 if i == 1 else 0.250) * rng.uniform(1.0, 1.3, n)
            p[:, names.index(f"Lc{i}")] = p[:, j] * rng.uniform(0.05, 0.95, n)
    t_hi = p[:, names.index("t_f")] * 1.2 if "t_f" in names else np.full(n, 2 * np.pi)
    layout = state_layout(sig.name)

    def state(size):
        if layout == "error":
            return rng.uniform(-0.3, 0.3, (n, size))
        return _angles_then_rates(rng, n)(size)

    def inputs(size):
        u = rng.uniform(-5.0, 5.0, (n, size))
        if size == 5:  # digital: disturbance, noise draws, sample flag
            u[:, 2:4] = rng.standard_normal((n, 2))
            u[:, 4] = rng.choice([0.0, 1.0], n)
        return u

    def memory(size):  # held torque, integral, last angles, last velocity, last error, queued torque
        m = rng.uniform(-1.0, 1.0, (n, size))
        m[:, 4:6] = rng.uniform(-np.pi, np.pi, (n, 2))
        return m

    special = {"t": lambda size: rng.uniform(-0.1, 1.0, (n, 1)) * t_hi[:, None], "x": state, "u": inputs,
               "y": lambda size: rng.uniform(-np.pi, np.pi, (n, size)), "m": memory}
    return _draw(rng, sig, n, p, special, (-1.0, 1.0))


def sampler_for(sig):
    """The sampler for a generated function, or None if it has none."""
    if sig.params == ARM_NAMES:
        return arm_sampler
    if "mp_mean" in sig.params or "x_o" in sig.params or "r_off1" in sig.params:
        return scenario_sampler
    if sig.model == "ngamsom" and sig.params[:13] == ARM_NAMES:
        return ngamsom_sampler
    return None
