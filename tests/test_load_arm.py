"""Arms as data, compiled (scarapid.load_arm) and checked (scarapid arm check).

Each structure is built once per session into a temporary ``SCARAPID_CACHE`` (as tests/test_runtime_build.py):
the 4-axis SCARA, a 3-link planar arm and the two paper arms as chains. The compiled arm must give what the
CasADi functions of the chain give (1e-12) and what Pinocchio gives from the chain's URDF (1e-10); the free
arm conserves its energy; the Zhang arm as a chain is the shipped Zhang model; the build is keyed by the
structure (a template), so another mass builds nothing; bad descriptions are refused before anything is built.
MuJoCo, a third engine, gives the 4-axis SCARA's M, h and forward dynamics (from an MJCF written here from the
chain, and from MuJoCo's own reading of the URDF twin) and those of two random chains compiled and checked
against Pinocchio (1e-12).
"""

from __future__ import annotations

import json
import multiprocessing
import pickle
from pathlib import Path

import numpy as np
import pytest

import scarapid
from scarapid import _runtime, arms
from scarapid._build import core
from scarapid.arms import Chain, Inertial, Joint, check, compiled
from scarapid.errors import MissingDependencyError, ParameterError
from tests.chain_samplers import random_chain

pytestmark = [pytest.mark.slow, pytest.mark.codegen]

ca = pytest.importorskip("casadi")
pytest.importorskip("yourdfpy")
from codegen.models import chain as chain_mod  # noqa: E402
from tests.test_chain import batch, functions  # noqa: E402

ROOT = Path(__file__).resolve().parent.parent
SCARA_TOML = ROOT / "examples" / "arms" / "scara4.toml"
SCARA_URDF = ROOT / "examples" / "arms" / "scara4.urdf"


def planar3() -> Chain:
    """A 3-link planar arm in the vertical x-z plane (gravity in the plane): three revolute joints about y."""
    joints = tuple(
        Joint(f"j{i}", "continuous", f"l{i}", origin_xyz_m=(0.0 if i == 1 else L, 0.0, 0.0), axis=(0.0, 1.0, 0.0),
              inertial=Inertial(m, (L / 2, 0.0, 0.0), ((m * 1e-3, 0, 0), (0, m * L**2 / 12, 0), (0, 0, m * L**2 / 12))),
              damping=0.1 * i)
        for i, (L, m) in enumerate(((0.4, 3.0), (0.3, 2.0), (0.2, 1.0)), start=1)
    )
    return Chain(joints, "planar3", tool_xyz_m=(0.2, 0.0, 0.0))


@pytest.fixture(scope="session")
def cache(tmp_path_factory):
    return tmp_path_factory.mktemp("scarapid-cache")


def load(cache, source):
    with pytest.MonkeyPatch.context() as mp:
        mp.setenv("SCARAPID_CACHE", str(cache))
        return scarapid.load_arm(source)


@pytest.fixture(scope="session")
def scara4(cache):
    return load(cache, SCARA_TOML)


@pytest.fixture(scope="session")
def paper_files(tmp_path_factory):
    """The two paper arms as chains, written as TOML and URDF: {model: (toml, urdf)}."""
    d = tmp_path_factory.mktemp("paper-arms")
    out = {}
    for model, make in (("zhang", arms.zhang_chain), ("ngamsom", arms.ngamsom_chain)):
        chain = make(scarapid.model(model).params)
        (d / f"{model}.urdf").write_text(chain.to_urdf())
        (d / f"{model}.toml").write_text(_toml(arms.to_table(chain)))
        out[model] = (d / f"{model}.toml", d / f"{model}.urdf")
    return out


def _toml(table: dict) -> str:
    def val(v):
        return json.dumps(v)  # numbers, strings and lists of them: TOML reads JSON's spelling

    lines = ["[arm]"] + [f"{k} = {val(v)}" for k, v in table.items() if k != "joints"]
    for j in table["joints"]:
        lines += ["", "[[arm.joints]]"] + [f"{k} = {val(v)}" for k, v in j.items()]
    return "\n".join(lines) + "\n"


def states(rng, n, nj):
    return (rng.uniform(-np.pi, np.pi, (n, nj)), rng.uniform(-3, 3, (n, nj)), rng.uniform(-10, 10, (n, nj)),
            rng.uniform(-20, 20, (n, nj)))


def close(got, want, rtol, what):
    scale = np.abs(want).max()
    np.testing.assert_allclose(got, want, rtol=rtol, atol=rtol * max(scale, 1e-300), err_msg=what)


def _nums(xs) -> str:
    return " ".join(repr(float(x)) for x in xs)


def mjcf(chain: Chain, limits: bool = True) -> str:
    """The chain in MuJoCo's MJCF, written from its description (not from its URDF).

    Each link is a body at its joint's origin (``euler`` in MuJoCo's extrinsic ``XYZ`` order is the
    URDF roll-pitch-yaw R = Rz Ry Rx), its joint a ``hinge`` or ``slide`` about the axis at the body's
    origin, its inertial with the full tensor about the centre of mass; the drive's rotor is the
    joint's armature J_r r^2 (as ``check`` gives it to Pinocchio) and the viscous damping MuJoCo's
    joint damping; the tool point a site. Coulomb friction is left out (scarapid's M, h and forward
    dynamics have none). MuJoCo's restrictions on a body, none of which a valid Chain can break: a
    moving body needs mass and principal moments above mjMINVAL (1e-15), and the principal moments must
    satisfy the triangle inequality A + B >= C ("use 'balanceinertia' to fix"; Chain refuses such a
    tensor already, but for a relative slack of TRIANGLE_TOL, 1e-12, for rounding). MuJoCo
    diagonalises a full tensor (principal moments and axes) at compile time, a rounding step Pinocchio
    does not take. Absolute angles are not written (MuJoCo's coordinates are the joint positions).
    """
    assert chain.angles == "relative"
    out = [f'<mujoco model="{chain.name}">', '  <compiler angle="radian" eulerseq="XYZ" autolimits="true"/>',
           f'  <option gravity="{_nums(chain.gravity_m_s2)}"/>', "  <worldbody>"]
    ind = "    "
    for j in chain.joints:
        out.append(f'{ind}<body name="{j.link}" pos="{_nums(j.origin_xyz_m)}" euler="{_nums(j.origin_rpy_rad)}">')
        ind += "  "
        if j.moving:
            armature = 0.0 if j.drive is None else j.drive.rotor_inertia_kg_m2 * j.drive.gear_ratio**2
            lim = j.limits
            rng = (f' range="{_nums((lim.lower, lim.upper))}"'
                   if limits and lim is not None and lim.lower is not None and lim.upper is not None else "")
            out.append(f'{ind}<joint name="{j.name}" type="{"slide" if j.kind == "prismatic" else "hinge"}" '
                       f'axis="{_nums(j.axis)}" damping="{j.damping!r}" armature="{armature!r}"{rng}/>')
        if j.inertial is not None:
            t = j.inertial.tensor(j.axis)
            out.append(f'{ind}<inertial pos="{_nums(j.inertial.com_m)}" mass="{j.inertial.mass_kg!r}" '
                       f'fullinertia="{_nums((t[0, 0], t[1, 1], t[2, 2], t[0, 1], t[0, 2], t[1, 2]))}"/>')
    out.append(f'{ind}<site name="{chain.tool_link}" pos="{_nums(chain.tool_xyz_m)}" '
               f'euler="{_nums(chain.tool_rpy_rad)}"/>')
    for _ in chain.joints:
        ind = ind[:-2]
        out.append(f"{ind}</body>")
    return "\n".join([*out, "  </worldbody>", "</mujoco>"])


def against_mujoco(mujoco, model, arm, q, qd, tau, rtol):
    """The arm's M, h = c + g + C qd, forward dynamics and tool pose equal MuJoCo's at the states (rtol).

    MuJoCo's qfrc_bias is c + g alone: its damping is a passive force, qfrc_passive = -C qd, so the
    arm's h is qfrc_bias - qfrc_passive; the forward dynamics is its qacc with qfrc_applied = tau
    (M^-1 (tau + qfrc_passive - qfrc_bias)). No constraint may be active (nefc = 0: the states are
    inside the joint limits and there is no contact or friction loss).
    """
    n_states, n = q.shape
    data = mujoco.MjData(model)
    want = {k: np.empty((n_states, *s)) for k, s in (("M", (n, n)), ("h", (n,)), ("qdd", (n,)), ("pos", (3,)),
                                                     ("R", (3, 3)))}
    for i in range(n_states):
        data.qpos[:], data.qvel[:], data.qfrc_applied[:] = q[i], qd[i], tau[i]
        mujoco.mj_forward(model, data)
        assert data.nefc == 0
        mujoco.mj_fullM(model, data, want["M"][i])
        want["h"][i] = data.qfrc_bias - data.qfrc_passive
        want["qdd"][i] = data.qacc
        if model.nsite:
            want["pos"][i], want["R"][i] = data.site_xpos[0], data.site_xmat[0].reshape(3, 3)
    M = np.reshape(arm.mass_matrix(q), (n_states, n, n))
    close(M, want["M"], rtol, "M")
    # h cancels near rest: its scale includes M's (as check.errors)
    h = arm.bias(q, qd)
    scale = np.abs(want["h"]).max() + np.abs(want["M"]).max()
    np.testing.assert_allclose(h, want["h"], rtol=rtol, atol=rtol * scale, err_msg="h")
    close(arm.forward_dynamics(q, qd, tau), want["qdd"], rtol, "forward dynamics")
    if model.nsite:
        pos, R = arm.fk_pose(q)
        close(pos, want["pos"], rtol, "tool position")
        close(R, want["R"], rtol, "tool rotation")


# ---- keyed by structure -------------------------------------------------------------------------
def test_template_derives_the_functions_of_the_description(rng):
    """Functions of template(d) at values(d) equal those of d itself, at random states (exactly, or 1e-15)."""
    for chain in (arms.load(SCARA_TOML), random_chain(rng, 3)):
        d = chain.to_dict()
        mine = functions(chain)
        tmpl = {g.function.name().split("_", 1)[1]: g.function
                for g in chain_mod.chain_functions("c", chain_mod.template(d))}
        assert sorted(tmpl) == sorted(mine)
        p = chain_mod.values(d, 1.3, 0.02)
        n, nj = 200, chain.n_joints
        q, qd, qdd, tau = states(rng, n, nj)
        args = {"q": q, "qd": qd, "qdd": qdd, "tau": tau, "p": p, "x": np.hstack([q, qd]), "u": tau,
                "t": np.zeros((n, 1)), "pos": np.column_stack([q[:, :2], *([q[:, 2:]] if nj == 4 else [])]),
                "branch": np.ones((n, 1))}
        for name, f in mine.items():
            ins = [args[k] for k in f.name_in()]
            for a, b in zip(batch(f, n, *ins), batch(tmpl[name], n, *ins), strict=True):
                close(b, a, 1e-15, f"{chain.name} {name}")


def test_numbers_share_one_cache_key_structure_does_not():
    chain = arms.load(SCARA_TOML)
    heavier = chain.with_(joints=(chain.joints[0], Joint(**{**vars(chain.joints[1]),
                                                            "inertial": Inertial(7.5, (0.2, 0.01, 0.0), 0.03)}),
                                  *chain.joints[2:]))
    assert compiled.family(heavier) != compiled.family(chain)  # scalar inertia: another structure
    lighter = chain.with_(joints=tuple(
        Joint(**{**vars(j), "inertial": Inertial(j.inertial.mass_kg * 0.5, j.inertial.com_m, j.inertial.inertia_kg_m2),
                 "origin_xyz_m": tuple(1.1 * x for x in j.origin_xyz_m), "damping": 2 * j.damping})
        for j in chain.joints), gravity_m_s2=(0.0, 0.0, -9.80665), name="lighter")
    assert lighter.digest() != chain.digest()
    assert _runtime.cache_key(compiled.family(lighter)) == _runtime.cache_key(compiled.family(chain))
    renamed = chain.with_(joints=(Joint(**{**vars(chain.joints[0]), "name": "base_joint"}), *chain.joints[1:]))
    assert _runtime.cache_key(compiled.family(renamed)) != _runtime.cache_key(compiled.family(chain))


def test_bad_input_is_refused_before_anything_is_built(tmp_path, monkeypatch):
    cache = tmp_path / "cache"
    monkeypatch.setenv("SCARAPID_CACHE", str(cache))
    from scarapid.config import read_toml

    table = read_toml(SCARA_TOML)["arm"]
    with pytest.raises(ParameterError, match="n = 0"):
        scarapid.load_arm({**table, "joints": []})
    bad = [dict(j) for j in table["joints"]]
    bad[1]["mass_kg"] = -2.0
    with pytest.raises(ParameterError, match=r"'elbow'.*mass_kg"):
        scarapid.load_arm({**table, "joints": bad})
    with pytest.raises(ParameterError, match=r"\.urdf or \.toml"):
        scarapid.load_arm(str(tmp_path / "arm.json"))
    assert not cache.exists() or not any(cache.iterdir())


# ---- the 4-axis SCARA --------------------------------------------------------------------------
def test_scara4_equals_its_casadi_functions(scara4, rng):
    arm, chain = scara4, arms.load(SCARA_TOML)
    assert arm.n_joints == 4 and arm.joint_names == ("shoulder", "elbow", "quill", "wrist")
    assert arm.build_report["built"] is True
    f = functions(chain)
    m_p, I_p = 1.5, 0.01
    loaded = arm.with_params(m_p=m_p, I_p=I_p)
    p = chain_mod.values(chain.to_dict(), m_p, I_p)
    n = 300
    q, qd, qdd, tau = states(rng, n, 4)
    pos, R = loaded.fk_pose(q)
    pairs = {
        "mass_matrix": (loaded.mass_matrix(q), batch(f["mass_matrix"], n, q, p)[0]),
        "bias": (loaded.bias(q, qd), batch(f["bias"], n, q, qd, p)[0]),
        "forward_dynamics": (loaded.forward_dynamics(q, qd, tau), batch(f["forward_dynamics"], n, q, qd, tau, p)[0]),
        "inverse_dynamics": (loaded.inverse_dynamics(q, qd, qdd), batch(f["inverse_dynamics"], n, q, qd, qdd, p)[0]),
        "fk": (loaded.fk(q), batch(f["fk"], n, q, p)[0]),
        "jacobian": (loaded.jacobian(q), batch(f["jacobian"], n, q, p)[0]),
        "fk_pose R": (R, batch(f["fk_pose"], n, q, p)[1]),
        "geometric_jacobian": (loaded.geometric_jacobian(q), batch(f["geometric_jacobian"], n, q, p)[0]),
    }
    for key, (got, want) in pairs.items():
        close(got, want.reshape(got.shape), 1e-12, key)
    np.testing.assert_array_equal(pos, loaded.fk(q))
    A, B = loaded.jacobians(q[0], qd[0], tau[0])
    dq, dqd, dtau = (np.asarray(a) for a in f["forward_dynamics_jac"](q[0], qd[0], tau[0], p))
    close(A, np.block([[np.zeros((4, 4)), np.eye(4)], [dq, dqd]]), 1e-12, "A")
    close(B[4:], dtau, 1e-12, "B")


def test_scara4_against_pinocchio(scara4):
    res = check.check(scara4)
    assert res["passed"], res
    assert set(res["max_rel_error"]) == set(check.QUANTITIES) and res["n_states"] == 1000 and res["n_joints"] == 4
    assert max(res["max_rel_error"].values()) <= 1e-10


@pytest.mark.parametrize("source", ["mjcf", "urdf"])
def test_scara4_against_mujoco(scara4, source, rng):
    """M, h and the forward dynamics equal MuJoCo's (1e-12) at 300 states inside the joint limits, gravity on.

    ``mjcf``: the MJCF of :func:`mjcf`, written from the TOML's chain. ``urdf``: MuJoCo's own reader of
    the URDF twin; it ignores <scarapid_drive>, so the armature J_r r^2 is set on its model, and it
    reads <dynamics friction> as friction loss (a constraint, not in scarapid's h), set to zero.
    q uniform inside the joint limits, qd inside the velocity limits, tau in [-20, 20] N*m or N.
    """
    mujoco = pytest.importorskip("mujoco")
    chain = arms.load(SCARA_TOML)
    armature = [j.drive.rotor_inertia_kg_m2 * j.drive.gear_ratio**2 for j in chain.moving_joints]
    if source == "mjcf":
        model = mujoco.MjModel.from_xml_string(mjcf(chain))
    else:
        model = mujoco.MjModel.from_xml_path(str(SCARA_URDF))
        assert model.nv == 4 and np.all(model.dof_armature == 0) and np.any(model.dof_frictionloss > 0)
        model.dof_armature[:] = armature
        model.dof_frictionloss[:] = 0.0
    np.testing.assert_array_equal(model.dof_damping, [j.damping for j in chain.moving_joints])
    np.testing.assert_allclose(model.dof_armature, armature, rtol=1e-15)
    np.testing.assert_array_equal(model.opt.gravity, chain.gravity_m_s2)
    lim = [j.limits for j in chain.moving_joints]
    np.testing.assert_array_equal(model.jnt_range, [[x.lower, x.upper] for x in lim])
    n = 300
    q = rng.uniform([x.lower for x in lim], [x.upper for x in lim], (n, 4))
    vmax = np.array([x.velocity for x in lim])
    qd, tau = rng.uniform(-vmax, vmax, (n, 4)), rng.uniform(-20, 20, (n, 4))
    against_mujoco(mujoco, model, scara4, q, qd, tau, 1e-12)


def test_scara4_ik_inverts_fk(scara4, rng):
    q = np.column_stack([rng.uniform(-1.5, 1.5, 100), rng.uniform(0.2, 2.5, 100), rng.uniform(0, 0.2, 100),
                         rng.uniform(-3, 3, 100)])
    pos, R = scara4.fk_pose(q)
    target = np.column_stack([pos, np.arctan2(R[:, 1, 0], R[:, 0, 0])])
    qi = scara4.ik(target, -1)
    np.testing.assert_allclose(scara4.fk(qi), pos, rtol=0, atol=1e-12)
    np.testing.assert_allclose((qi[:, [0, 1, 3]] - q[:, [0, 1, 3]] + np.pi) % (2 * np.pi) - np.pi, 0, atol=1e-9)
    np.testing.assert_allclose(qi[:, 2], q[:, 2], atol=1e-12)
    with pytest.raises(scarapid.WorkspaceError, match="beyond reach"):
        scara4.ik([0.7, 0.0, 0.2, 0.0])


def test_free_arm_conserves_energy(scara4):
    """Gravity on, damping 0 (the drives' rotors included): E = T + V drifts < 1e-8 relative with rtol 1e-10."""
    free = scara4.with_params(**{f"j{i}_damping": 0.0 for i in range(1, 5)})
    t = np.linspace(0.0, 1.0, 201)
    x0 = np.array([0.3, 1.2, 0.1, -0.5, 1.0, -2.0, 0.3, 3.0])
    res = free.simulate(t, x0, method="dopri5", rtol=1e-10, atol=1e-12)
    n = free.n_joints
    T, V = free.energy(res.x[:, :n], res.x[:, n:])
    E = np.asarray(T) + np.asarray(V)
    scale = np.abs(T).max() + np.abs(V).max()
    assert np.abs(E - E[0]).max() < 1e-8 * scale, np.abs(E - E[0]).max() / scale
    assert np.ptp(res.x[:, 0]) > 0.1  # it moved
    damped = scara4.simulate(t, x0, method="dopri5", rtol=1e-10, atol=1e-12)
    Td, Vd = scara4.energy(damped.x[:, :n], damped.x[:, n:])
    assert (np.asarray(Td) + np.asarray(Vd))[-1] < E[0] - 1e-3 * scale  # damping takes energy out


def test_a_second_load_with_another_mass_builds_nothing(scara4, cache, tmp_path):
    from scarapid.config import read_toml

    table = read_toml(SCARA_TOML)["arm"]
    table["joints"][1]["mass_kg"] = 6.5
    table["gravity_m_s2"] = [0.0, 0.0, -9.80665]
    other = load(cache, table)
    assert other.build_report["built"] is False and other.name == scara4.name
    assert other.params["j2_mass_kg"] == 6.5 and scara4.params["j2_mass_kg"] == 5.0
    q = np.array([0.1, 0.7, 0.05, 0.2])
    assert not np.allclose(other.mass_matrix(q), scara4.mass_matrix(q))
    np.testing.assert_array_equal(other.mass_matrix(q), scara4.with_params(j2_mass_kg=6.5).mass_matrix(q))
    assert len([p for p in cache.iterdir() if not p.name.startswith(".")]) >= 1


def test_methods_reach_their_kernels_through_plain_attributes(scara4):
    """No ``__getattr__`` on an arm's classes (its hook slows every attribute read and method call of an arm):
    each kernel is bound on first use and is the arm's own attribute from then on, for chains and the shipped arms."""
    q = np.array([0.1, 0.7, 0.05, 0.2])
    # fresh arms: the session's scara4 has had its kernels bound by the tests before this one
    for arm in (scara4.with_params(), scarapid.model("zhang"), scarapid.model("ngamsom")):
        assert all("__getattr__" not in vars(cls) for cls in type(arm).__mro__[:-1]), type(arm).__mro__
        x = q[: arm.n_joints]
        assert "_k_bias" not in vars(arm)
        h = arm.bias(x, 2 * x)
        kernel = vars(arm)["_k_bias"]
        assert isinstance(kernel, core.Bound) and arm._k_bias is kernel
        assert arm.bias(x, 2 * x).tobytes() == h.tobytes()
        assert type(arm)._k_bias is not kernel  # the class keeps the descriptor for the next arm
        with pytest.raises(AttributeError, match="no_such_thing"):
            arm.no_such_thing  # noqa: B018


def test_repr_with_params_and_pickle(scara4, cache, monkeypatch):
    assert repr(scara4) == ("scarapid.load_arm(<chain 'scara4': 4 joints shoulder, elbow, quill, wrist>)")
    heavy = scara4.with_params(m_p=2.0, j1_damping=0.5)
    assert repr(heavy).endswith(".with_params(j1_damping=0.5, m_p=2)")
    with pytest.raises(ParameterError, match="j9_mass_kg"):
        scara4.with_params(j9_mass_kg=1.0)
    with pytest.raises(ParameterError, match="j2_mass_kg"):
        scara4.with_params(j2_mass_kg=-1.0)
    back = pickle.loads(pickle.dumps(heavy))
    assert type(back) is type(heavy) and dict(back.params) == dict(heavy.params) and back.name == heavy.name
    q = np.random.default_rng(5).uniform(-2, 2, (20, 4))
    assert back.mass_matrix(q).tobytes() == heavy.mass_matrix(q).tobytes()
    monkeypatch.setenv("SCARAPID_CACHE", str(cache))  # the worker loads the family from the session's cache
    with multiprocessing.get_context("spawn").Pool(1) as pool:  # a fresh interpreter: the arm crosses by pickle
        M = pool.apply(scarapid.Arm.mass_matrix, (heavy, q))
        built = pool.apply(getattr, (heavy, "build_report"))
    assert M.tobytes() == heavy.mass_matrix(q).tobytes()
    assert built["built"] is False  # loaded from the cache


# ---- other arms -------------------------------------------------------------------------------
def test_three_link_planar_arm(cache, rng):
    chain = planar3()
    arm = load(cache, chain)
    assert arm.n_joints == 3 and arm.joint_names == ("j1", "j2", "j3")
    res = check.check(arm, n_states=300)
    assert res["passed"], res
    with pytest.raises(ParameterError, match="no closed-form inverse kinematics"):
        arm.ik([0.5, 0.0])
    f = functions(chain)
    p = chain_mod.values(chain.to_dict())
    q, qd, _, tau = states(rng, 100, 3)
    close(arm.forward_dynamics(q, qd, tau), batch(f["forward_dynamics"], 100, q, qd, tau, p)[0], 1e-12, "fd")
    sys = arm.linearize(np.zeros(3), np.zeros(3)) if _has_control() else None
    if sys is not None:
        assert sys.nstates == 6 and sys.ninputs == 3


#: two random chains small enough to build in make test, (seed, moving joints); between them every
#: joint kind, fixed frames with and without mass, drives and friction. The random chains' build time
#: grows steeply with their rotary joints (random axes and rotations everywhere): a 4-joint chain with
#: three of them compiles for many minutes
RANDOM_CHAINS = ((43, 3), (16, 4))


@pytest.fixture(scope="session")
def random_arms(cache):
    """The compiled arms of the :data:`RANDOM_CHAINS` (random axes, offsets, rotations, full tensors, gravity)."""
    chains = [random_chain(np.random.default_rng(seed), n) for seed, n in RANDOM_CHAINS]
    assert {j.kind for c in chains for j in c.joints} == {"revolute", "prismatic", "continuous", "fixed"}
    return [(c, load(cache, c)) for c in chains]


def test_random_chains_pass_arm_check(random_arms):
    """The compiled random chains agree with Pinocchio (``scarapid arm check``) to 1e-10 at 1000 states each."""
    for chain, arm in random_arms:
        res = check.check(arm)
        assert res["passed"] and res["n_joints"] == chain.n_joints == arm.n_joints, res
        assert set(res["max_rel_error"]) == set(check.QUANTITIES)
        for what, err in res["max_rel_error"].items():
            assert err < 1e-10, (chain.n_joints, what, err)


def test_random_chains_against_mujoco(random_arms, rng):
    """The compiled random chains' M, h, forward dynamics and tool pose equal MuJoCo's (1e-12), 300 states.

    Without joint limits in the MJCF (q in [-pi, pi], as ``arm check`` draws them), qd in [-3, 3], tau in
    [-20, 20]: rotated joint frames and full, rotated inertia tensors, which the SCARA does not have.
    """
    mujoco = pytest.importorskip("mujoco")
    for chain, arm in random_arms:
        n = chain.n_joints
        model = mujoco.MjModel.from_xml_string(mjcf(chain, limits=False))
        q, qd, _, tau = states(rng, 300, n)
        against_mujoco(mujoco, model, arm, q, qd, tau, 1e-12)


def _has_control() -> bool:
    try:
        import control  # noqa: F401
    except ImportError:
        return False
    return True


def test_zhang_as_a_chain_is_the_zhang_model(cache, paper_files, rng):
    shipped = scarapid.model("zhang")  # its default payload (m_p, I_p at the tip) is not part of the chain file
    arm = load(cache, paper_files["zhang"][0])
    assert arm.angles == "absolute" and arm.n_joints == 2 and arm.params["m_p"] == 0.0 < shipped.params["m_p"]
    arm = arm.with_params(m_p=shipped.params["m_p"], I_p=shipped.params["I_p"])
    q, qd, _, tau = states(rng, 500, 2)
    close(arm.mass_matrix(q), shipped.mass_matrix(q), 1e-13, "M")
    close(arm.forward_dynamics(q, qd, tau), shipped.forward_dynamics(q, qd, tau), 1e-13, "FD")
    close(arm.fk(q)[:, :2], shipped.fk(q), 1e-13, "fk")
    xy = np.column_stack([rng.uniform(0.15, 0.45, 50), rng.uniform(-0.3, 0.3, 50)])
    close(arm.ik(xy, -1), shipped.ik(xy, -1), 1e-12, "ik")
    assert arm.reach == pytest.approx(shipped.reach, rel=1e-15)


# ---- scarapid arm check -----------------------------------------------------------------------
def _cli(capsys, *argv):
    from scarapid.cli import main

    code = main(list(argv))
    out = capsys.readouterr()
    return code, out.out, out.err


@pytest.mark.parametrize("which", [pytest.param("scara4.toml"), pytest.param("scara4.urdf"),
                                   "zhang.toml", "zhang.urdf", "ngamsom.toml", "ngamsom.urdf"])
def test_arm_check_passes(which, cache, paper_files, capsys, monkeypatch, request):
    monkeypatch.setenv("SCARAPID_CACHE", str(cache))
    stem, ext = which.split(".")
    if stem == "scara4":
        request.getfixturevalue("scara4")  # built once per session
    path = {"scara4": (SCARA_TOML, SCARA_URDF)}.get(stem) or paper_files[stem]
    code, out, err = _cli(capsys, "arm", "check", str(path[0 if ext == "toml" else 1]), "--json")
    assert code == 0, err
    data = json.loads(out)
    assert set(data) == {"passed", "max_rel_error", "n_states", "n_joints"}
    assert data["passed"] is True and data["n_states"] == 1000
    assert data["n_joints"] == (4 if stem == "scara4" else 2)
    assert max(data["max_rel_error"].values()) <= 1e-10


def test_arm_check_fails_on_a_corrupted_mass_matrix(cache, paper_files, capsys, monkeypatch):
    monkeypatch.setenv("SCARAPID_CACHE", str(cache))
    real = compiled.ChainArm.mass_matrix
    monkeypatch.setattr(compiled.ChainArm, "mass_matrix", lambda self, q: real(self, q) * (1 + 1e-8))
    zhang = str(paper_files["zhang"][0])
    code, out, _ = _cli(capsys, "arm", "check", zhang, "--json")
    assert code == 1
    data = json.loads(out)
    assert data["passed"] is False
    assert data["max_rel_error"]["mass_matrix"] > 1e-10 >= data["max_rel_error"]["forward_dynamics"]
    code, out, _ = _cli(capsys, "arm", "check", zhang)
    assert code == 1 and "FAILED" in out and "mass_matrix" in out


def test_arm_check_without_pinocchio_names_pin(monkeypatch, capsys, tmp_path):
    import sys

    monkeypatch.setitem(sys.modules, "pinocchio", None)
    monkeypatch.setenv("SCARAPID_CACHE", str(tmp_path / "cache"))
    code, _, err = _cli(capsys, "arm", "check", str(SCARA_TOML))
    assert code == 2 and "pip install pin" in err
    assert not (tmp_path / "cache").exists()  # refused before a build
    with pytest.raises(MissingDependencyError, match="pip install pin"):
        check.pinocchio_model(arms.load(SCARA_TOML))
