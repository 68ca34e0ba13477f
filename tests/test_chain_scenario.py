"""Scenarios on chain arms: ``[arm]`` as ``[[arm.joints]]`` tables or a URDF, closed loops built on demand.

The closed loops of a chain are derived from its template by the same codegen as the paper arms'
(``codegen/models/closed_loop.py``, sized n). Checked here: Ngamsom's arm written as a chain runs
Ngamsom's case 1 (continuous and digital) to the shipped model's trajectory within rounding; the
chain read from its URDF twin gives the same bits as from its TOML table; the 4-axis SCARA's
closed loop (PID on a joint sinusoid, friction, a payload) equals, at random states, the same loop
written independently with Pinocchio's forward dynamics from the chain's URDF; a Cartesian move on
a chain is refused naming the joint-space kinds.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

import scarapid
from scarapid import arms
from scarapid.errors import ParameterError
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


def test_cartesian_move_on_a_chain_is_refused(ngamsom_table):
    doc = document("zhang")
    doc["arm"] = ngamsom_table
    with pytest.raises(ParameterError, match=r"\[reference\] kind 'lspb'.*joint space.*'sinusoid'"):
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
