"""Random serial chains for tests/test_chain.py: random kinds, axes, offsets, full inertia tensors."""

from __future__ import annotations

import numpy as np

from scarapid.arms import Chain, Drive, Friction, Inertial, Joint, Limits


def _unit(rng):
    a = rng.normal(size=3)
    return tuple(float(x) for x in a / np.linalg.norm(a))


def _rotation(rng):
    Q, R = np.linalg.qr(rng.normal(size=(3, 3)))
    return Q * np.sign(np.diag(R))


def tensor(rng, mass):
    """A centroidal tensor R diag(lam) R^T of a random box: positive definite, triangle inequality held."""
    a, b, c = rng.uniform(0.02, 0.4, 3)
    lam = mass / 12 * np.array([b * b + c * c, a * a + c * c, a * a + b * b])
    R = _rotation(rng)
    t = R @ np.diag(lam) @ R.T
    t = 0.5 * (t + t.T)
    return tuple(tuple(float(x) for x in row) for row in t)


def random_chain(rng, n=None, *, fixed=True) -> Chain:
    n = int(rng.integers(1, 7)) if n is None else n
    joints = []
    k = 0
    while k < n:
        if fixed and joints and rng.uniform() < 0.2:
            massless = rng.uniform() < 0.5
            m = float(rng.uniform(0.2, 2))
            com = tuple(rng.uniform(-0.2, 0.2, 3).tolist())
            xyz, rpy = tuple(rng.uniform(-0.3, 0.3, 3).tolist()), tuple(rng.uniform(-np.pi, np.pi, 3).tolist())
            joints.append(Joint(f"f{len(joints)}", "fixed", f"fl{len(joints)}", xyz, rpy,
                                inertial=None if massless else Inertial(m, com, tensor(rng, m))))
            continue
        kind = str(rng.choice(["revolute", "prismatic", "continuous"]))
        m = float(rng.uniform(0.5, 5))
        lim = None
        if kind != "continuous":
            lo = float(rng.uniform(-2, 0))
            lim = Limits(lo, lo + float(rng.uniform(0.1, 3)), float(rng.uniform(1, 5)) if rng.uniform() < 0.5 else None,
                         float(rng.uniform(5, 50)) if rng.uniform() < 0.5 else None)
        joints.append(
            Joint(
                f"j{k + 1}",
                kind,
                f"link{k + 1}",
                tuple(rng.uniform(-0.3, 0.3, 3).tolist()),
                tuple(rng.uniform(-np.pi, np.pi, 3).tolist()),
                _unit(rng),
                Inertial(m, tuple(rng.uniform(-0.2, 0.2, 3).tolist()), tensor(rng, m)),
                float(rng.uniform(0, 0.5)),
                Friction(float(rng.uniform(0, 1)), float(rng.uniform(0, 0.5)), float(rng.uniform(0.01, 1)))
                if rng.uniform() < 0.3 else None,
                Drive(float(rng.uniform(1e-5, 1e-3)), float(rng.choice([-1, 1]) * rng.uniform(5, 100)),
                      float(rng.uniform(0.5, 5)) if rng.uniform() < 0.5 else None) if rng.uniform() < 0.5 else None,
                lim,
            )
        )
        k += 1
    g = rng.normal(size=3)
    return Chain(tuple(joints), "random", tool_xyz_m=tuple(rng.uniform(-0.2, 0.2, 3).tolist()),
                 tool_rpy_rad=tuple(rng.uniform(-np.pi, np.pi, 3).tolist()),
                 gravity_m_s2=tuple((9.81 * g / np.linalg.norm(g)).tolist()))
