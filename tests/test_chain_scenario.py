"""Scenarios on chain arms: ``[arm]`` as ``[[arm.joints]]`` tables or a URDF, closed loops built on demand.

The closed loops of a chain are derived from its template by the same codegen as the paper arms'
(``codegen/models/closed_loop.py``, sized n). Checked here: Ngamsom's arm written as a chain runs
Ngamsom's case 1 (continuous and digital) to the shipped model's trajectory within rounding; the
chain read from its URDF twin gives the same bits as from its TOML table; the 4-axis SCARA's
closed loop (PID on a joint sinusoid, friction, a payload) equals, at random states, the same loop
written independently with Pinocchio's forward dynamics from the chain's URDF. Cartesian moves on a
planar 2R chain: the chain's inverse kinematics and its rate maps invert its forward kinematics (an
offset chain too); Zhang's arm written as a chain runs the shipped ``zhang`` preset (LSPB, drive-level
PID) and a PID with feed-forward on a quintic in tip space to the shipped arm's trajectories within
rounding; a path beyond the chain's reach is refused naming joint 1's workspace; a Cartesian move on
a chain that is not planar 2R is refused naming the joint-space kinds.
"""

from __future__ import annotations

import dataclasses
from pathlib import Path

import numpy as np
import pytest

import scarapid
from scarapid import arms
from scarapid.errors import ParameterError, TrajectoryError
from scarapid.scenario.presets import document

pytestmark = [pytest.mark.slow, pytest.mark.codegen]

ca = pytest.importorskip("casadi")
pytest.importorskip("yourdfpy")

ROOT = Path(__file__).resolve().parents[1]
SCARA4 = ROOT / "examples" / "arms" / "scara4.toml"


def _case1(arm_table: dict, **changes: object) -> scarapid.Scenario:
    """Ngamsom's case 1 over 4 s on ``arm_table``; the payload inertia rule given (a chain declares none)."""
    doc = document("ngamsom-case1")
    doc["arm"] = arm_table
    doc["payload"]["inertia_factor_m2"] = 0.005  # the ngamsom model's own I_p = 0.005 m^2 m_p
    doc["simulation"]["t_end"] = 4.0
    return scarapid.load_scenario(doc, changes or None)


@pytest.fixture(scope="module")
def ngamsom_table() -> dict:
    return arms.to_table(arms.ngamsom_chain(scarapid.model("ngamsom").params))


@pytest.mark.parametrize("digital", [False, True], ids=["continuous", "digital"])
def test_ngamsom_as_a_chain_runs_the_shipped_trajectory(ngamsom_table, digital):
    changes = {"controller.sample_time_s": 0.001} if digital else {}
    shipped = scarapid.load_scenario("ngamsom-case1", {"simulation.t_end": 4.0, **changes}).run()
    sc = _case1(ngamsom_table, **changes)
    assert sc.arm.name.startswith("rt_") and sc.arm.n_joints == 2
    got = sc.run()
    # the same mechanics through another derivation (spatial kinematics, Lagrangian of the chain): rounding
    # only, amplified over 4 s of a loop whose error first grows to 2.5 rad (measured 3e-15 rad over 20 s)
    assert np.max(np.abs(got.q - shipped.q)) < 1e-10
    assert np.max(np.abs(got.tau - shipped.tau)) < 1e-7
    assert got.tip.shape == (got.q.shape[0], 3)  # a chain's tool point is three-dimensional
    assert np.max(np.abs(got.tip[:, :2] - shipped.tip)) < 1e-10


def test_urdf_twin_gives_the_same_bits(ngamsom_table, tmp_path):
    chain = arms.from_table(ngamsom_table)
    (tmp_path / "arm.urdf").write_text(chain.to_urdf())
    toml = (ROOT / "src" / "scarapid" / "scenario" / "presets" / "ngamsom-case1.toml").read_text()
    toml = toml.replace('[arm]\nmodel = "ngamsom"', '[arm]\nurdf = "arm.urdf"\nangles = "relative"', 1)
    (tmp_path / "case.toml").write_text(toml)
    from_urdf = scarapid.load_scenario(tmp_path / "case.toml", {"simulation.t_end": 1.0,
                                                                 "payload.inertia_factor_m2": 0.005})
    from_table = _case1(ngamsom_table, **{"simulation.t_end": 1.0})
    assert from_urdf.arm.name == from_table.arm.name
    a, b = from_urdf.run(), from_table.run()
    assert a.q.tobytes() == b.q.tobytes() and a.tau.tobytes() == b.tau.tobytes()


def test_cartesian_move_on_a_chain_that_is_not_planar_is_refused(ngamsom_table):
    doc = document("zhang")
    tilted = [ngamsom_table["joints"][0], {**ngamsom_table["joints"][1], "axis": [0.0, 1.0, 0.0]}]
    doc["arm"] = {**ngamsom_table, "joints": tilted}  # the elbow about y: the tool leaves the plane
    with pytest.raises(ParameterError, match=r"\[reference\] kind 'lspb'.*2 joints.*not a planar 2R.*joint space"
                                             r".*'sinusoid'"):
        scarapid.load_scenario(doc)


# ---- Cartesian moves on a planar 2R chain --------------------------------------------------------------
@pytest.fixture(scope="module")
def zhang_table() -> dict:
    return arms.to_table(arms.zhang_chain(scarapid.model("zhang").params))


def _offset_chain() -> arms.Chain:
    """A planar 2R chain with joint 1 off the origin and its links and tool off their x axes."""
    p = dict(scarapid.model("ngamsom").params)
    chain = arms.ngamsom_chain(p)
    j1, j2 = chain.joints
    j1 = dataclasses.replace(j1, origin_xyz_m=(0.05, -0.03, 0.2))
    j2 = dataclasses.replace(j2, origin_xyz_m=(0.3, 0.06, 0.01))
    return dataclasses.replace(chain, joints=(j1, j2), tool_xyz_m=(0.22, -0.04, 0.0))


@pytest.mark.parametrize("which", ["zhang", "ngamsom", "offset"])
def test_planar_chain_inverse_kinematics_inverts_its_forward_kinematics(which, rng):
    """ik, ik_vel, ik_acc and elbow_cos of a planar 2R chain (the closed loops' Cartesian references) against
    the chain's own fk, fk_vel, fk_acc: fk(ik(P)) = P, J_xy ik_vel = v, the tip acceleration of ik_acc = a,
    and elbow_cos the law of cosines of the triangle joint 1, joint 2, tool."""
    from codegen.models import chain as chain_model
    from codegen.models import chain_params as cp

    chain = _offset_chain() if which == "offset" else getattr(arms, f"{which}_chain")(scarapid.model(which).params)
    d = chain.to_dict()
    assert cp.ik_kind(d) == "planar_2r"
    A = chain_model.ChainFunctions(d)
    prm = dict(zip(A.names, cp.values(d)))
    x0, y0 = prm["j1_origin_x_m"], prm["j1_origin_y_m"]
    L1, L2 = np.hypot(prm["j2_origin_x_m"], prm["j2_origin_y_m"]), np.hypot(prm["tool_x_m"], prm["tool_y_m"])
    f = {k: lambda *a, k=k: np.asarray(getattr(A, k)(*a, prm)).ravel() for k in
         ("ik", "ik_vel", "ik_acc", "fk", "fk_vel", "fk_acc", "elbow_cos")}
    for _ in range(50):
        rho, th = rng.uniform(abs(L1 - L2) + 0.02, L1 + L2 - 0.02), rng.uniform(-np.pi, np.pi)
        P = np.array([x0 + rho * np.cos(th), y0 + rho * np.sin(th)])
        for branch in (1.0, -1.0):
            q = f["ik"](P, branch)
            np.testing.assert_allclose(f["fk"](q)[:2], P, rtol=0, atol=1e-14)
            c = (rho**2 - L1**2 - L2**2) / (2 * L1 * L2)  # the law of cosines
            assert abs(f["elbow_cos"](P)[0] - c) < 1e-13
            v, a = rng.uniform(-1, 1, 2), rng.uniform(-5, 5, 2)
            qd = f["ik_vel"](q, v)
            np.testing.assert_allclose(f["fk_vel"](q, qd)[:2], v, rtol=0, atol=1e-12 * (1 + np.abs(qd).max()))
            qdd = f["ik_acc"](q, qd, a)
            np.testing.assert_allclose(f["fk_acc"](q, qd, qdd)[:2], a, rtol=0,
                                       atol=1e-12 * (1 + np.abs(qdd).max() + np.abs(qd).max() ** 2))


def _zhang_doc(arm_table: dict | None = None, **sections: dict) -> dict:
    """The ``zhang`` preset (on ``arm_table`` if given) with some sections replaced. The chain declares no
    payload (its m_p is 0): the preset's [payload] gives the 2 kg at the tip, as the zhang model's own m_p."""
    doc = document("zhang")
    if arm_table is not None:
        doc["arm"] = arm_table
    doc.update(sections)
    return doc


def test_zhang_as_a_chain_runs_the_shipped_preset(zhang_table):
    sc = scarapid.load_scenario(_zhang_doc(zhang_table))
    assert sc.arm.name.startswith("rt_") and sc.arm.ik_kind == "planar_2r"
    assert sc.arm.params["m_p"] == 0.0 and sc.payload.mass_kg == scarapid.model("zhang").params["m_p"] == 2.0
    got = sc.run()
    shipped = scarapid.load_scenario("zhang").run()
    # the same mechanics through another derivation: rounding only (measured 1.1e-15 rad, 2.3e-13 N*m, 3.9e-16 m)
    assert np.max(np.abs(got.q - shipped.q)) < 1e-12
    assert np.max(np.abs(got.tau - shipped.tau)) < 1e-10
    assert got.tip.shape == got.tip_ref.shape == (got.q.shape[0], 2)  # the plane of a Cartesian move
    assert np.max(np.abs(got.tip - shipped.tip)) < 1e-12
    assert np.max(np.abs(got.tip_ref - shipped.tip_ref)) < 1e-12
    for k in ("e_tf_mm", "J_mm2", "max_e_mm"):
        assert got.metrics[k] == pytest.approx(shipped.metrics[k], rel=1e-9), k


def test_pid_ff_quintic_in_tip_space_on_the_zhang_chain(zhang_table):
    sections = {
        "reference": {"kind": "quintic", "start_m": [0.45, 0.1], "end_m": [0.15, 0.3], "t_f_s": 1.0, "branch": -1},
        "controller": {"kind": "pid_ff", "KP": [400.0, 150.0], "KI": [800.0, 300.0], "KD": [30.0, 10.0],
                       "estimate": "constant", "payload_estimate_kg": 1.0},
    }
    got = scarapid.load_scenario(_zhang_doc(zhang_table, **sections)).run()
    shipped = scarapid.load_scenario(_zhang_doc(**sections)).run()  # ppoly_tip on the zhang model, built on demand
    # rounding only (measured 4.4e-16 rad, 4.4e-15 N*m, 1.7e-16 m)
    assert np.max(np.abs(got.q - shipped.q)) < 1e-12
    assert np.max(np.abs(got.tau - shipped.tau)) < 1e-11
    assert np.max(np.abs(got.tip - shipped.tip)) < 1e-12
    np.testing.assert_allclose(got.tip_ref[-1], [0.15, 0.3], rtol=0, atol=1e-15)
    assert got.metrics["e_tf_mm"] == pytest.approx(shipped.metrics["e_tf_mm"], rel=1e-9)
    assert 0 < got.metrics["e_tf_mm"] < 1  # the payload estimate is off by 1 kg: a small error, not none


def test_a_path_beyond_the_chains_reach_is_refused(zhang_table):
    doc = _zhang_doc(zhang_table, reference={"kind": "lspb", "start_m": [0.6, 0.0], "end_m": [0.3, 0.1],
                                             "t_f_s": 1.0, "t_b_s": 0.3})
    with pytest.raises(TrajectoryError, match=r"starts at t = 0\.0000 s.*50\.00 mm beyond reach.*550\.00 mm about "
                                              "joint 1"):
        scarapid.load_scenario(doc)


def test_four_joint_closed_loop_against_pinocchio(rng):
    """The scara4 PID loop on a joint sinusoid, derived for n = 4, against the loop written with pinocchio.aba."""
    pytest.importorskip("pinocchio")
    from codegen.models import chain as chain_model
    from codegen.models import chain_params as cp
    from scarapid.arms import check

    chain = arms.load(SCARA4)
    d = chain.to_dict()
    n = chain.n_joints
    fns = {g.function.name(): g for g in chain_model.spec("t", cp.template(d), [["sinusoid", "pid"]]).build()}
    rhs = fns["t_sinusoid_pid_rhs"]
    assert rhs.meta["closed_loop"]["state_names"][:n] == [f"int_e{k}" for k in range(1, n + 1)]
    own = dict(zip([e.name for e in cp.parameters(d)], cp.values(d)))
    for _ in range(20):
        m_p, I_p = rng.uniform(0, 3), rng.uniform(0, 0.02)
        prm = {**own, "mp_mean": m_p, "mp_amp": 0.0, "mp_w": 0.0, "mp_phi": 0.0, "Ip_offset": I_p, "Ip_factor": 0.0,
               "aw_mode": 0.0, "aw_gain": 0.0, "v_s": 0.1, "eps_f": 0.02}
        off, amp, w, phi = (rng.uniform(-0.5, 0.5, n) for _ in range(4))
        off[2] = 0.1  # the quill inside its stroke
        K = rng.uniform(-50, 50, (n, 3 * n))
        Fc, Fs = rng.uniform(0, 2, n), rng.uniform(0, 1, n)
        for k in range(n):
            prm.update({f"r_off{k + 1}": off[k], f"r_amp{k + 1}": amp[k], f"r_w{k + 1}": w[k],
                        f"r_phi{k + 1}": phi[k], f"tau_lim{k + 1}": 0.0, f"Fc{k + 1}": Fc[k], f"Fs{k + 1}": Fs[k]})
            prm.update({f"K{k + 1}_{j + 1}": K[k, j] for j in range(3 * n)})
        p = np.array([prm[name] for name in rhs.params])
        t, x, u = rng.uniform(0, 5), rng.uniform(-0.2, 0.2, 3 * n), rng.uniform(-1, 1, n)
        got = np.asarray(rhs.function(t, x, u, p)).ravel()

        arg = w * t + phi
        q_d, qd_d, qdd_d = off + amp * np.sin(arg), amp * w * np.cos(arg), -amp * w * w * np.sin(arg)
        e, ed = x[n:2 * n], x[2 * n:]
        q, qd = q_d - e, qd_d - ed
        friction = -(Fc + Fs * np.exp(-((qd / 0.1) ** 2))) * np.tanh(qd / 0.02)
        tau = -K @ x + u + friction
        qdd = check.reference(chain, m_p, I_p, q[None], qd[None], np.zeros((1, n)), tau[None])["forward_dynamics"][0]
        want = np.concatenate([e, ed, qdd_d - qdd])
        np.testing.assert_allclose(got, want, rtol=0, atol=1e-9 * np.abs(want).max())


def test_four_joint_loop_family_builds_and_passes_its_check():
    """Every function of the scara4 loop family, continuous and digital, compiled and checked against CasADi."""
    from scarapid import _runtime
    from scarapid.arms.compiled import BUILDER, chain_params

    template = chain_params().template(arms.load(SCARA4).to_dict())
    report = _runtime.build(_runtime.Family(BUILDER, {"chain": template, "loops": [["sinusoid", "pid"]]}))
    stems = {f.split("_", 2)[2] for f in report["functions"]}
    assert {"sinusoid_reference", "sinusoid_pid_rhs", "sinusoid_pid_tracking_state", "sinusoid_pid_digital_step",
            "sinusoid_pid_digital_jump"} <= stems
    sig = scarapid.kernels.signature(next(f for f in report["functions"] if f.endswith("_sinusoid_pid_digital_rhs")))
    assert dict(sig.inputs)["x"] == (8 * 4, 1)  # (q, qd, six memories) of four joints
