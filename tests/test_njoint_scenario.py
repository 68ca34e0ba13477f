"""Scenarios on arms of n joints: the 4-axis SCARA (RRPR, a prismatic quill) from its TOML chain.

Per-joint keys take one value per joint (a key's uniform default stands for every joint). Checked:
computed torque with the exact internal model makes every joint's error obey the linear third-order
law e''' + K_d e'' + K_p e' + K_i e = 0 whatever the arm, so the compiled 4-joint run must follow
the matrix exponential of that law from its initial error (gravity, damping, Coriolis and the
payload all cancelled); a digital controller converges to the continuous one as T_s -> 0; keys of
the wrong length, a wrong K shape and the two-joint designs are refused naming the key.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from scipy.linalg import expm

import scarapid
from scarapid import arms
from scarapid.errors import ParameterError

pytestmark = [pytest.mark.slow, pytest.mark.codegen]

pytest.importorskip("casadi")

ROOT = Path(__file__).resolve().parents[1]
KP, KD, KI = (400.0, 900.0, 2500.0, 100.0), (40.0, 60.0, 100.0, 20.0), (1000.0, 3000.0, 5000.0, 100.0)


def scara4_doc(**sections) -> dict:
    chain = arms.load(ROOT / "examples" / "arms" / "scara4.toml")
    doc = {"arm": arms.to_table(chain),
           "reference": {"kind": "sinusoid", "amplitude_rad": [0.5, 0.8, 0.05, 1.0],
                         "frequency_rad_s": [1.0, 2.0, 3.0, 1.5], "offset_rad": [0.0, 0.5, 0.1, 0.0]},
           "controller": {"kind": "ctc", "estimate": "exact", "kp_per_s2": list(KP), "kd_per_s": list(KD),
                          "ki_per_s3": list(KI)},
           "payload": {"kind": "constant", "mass_kg": 1.5, "inertia_kg_m2": 0.002},
           "initial": {"q_rad": [0.1, 0.4, 0.12, -0.05]},
           "simulation": {"method": "dopri5", "rtol": 1e-10, "atol": 1e-12, "t_end": 1.0, "output_dt": 0.01}}
    doc.update(sections)
    return doc


def test_exact_computed_torque_follows_the_linear_error_law():
    sc = scarapid.load_scenario(scara4_doc())
    assert sc.arm.n_joints == 4 and sc.arm.joint_names == ("shoulder", "elbow", "quill", "wrist")
    r = sc.run()
    assert r.q.shape == (101, 4) and r.tau.shape == (101, 4) and r.tip.shape == (101, 3)
    e0 = r.e[0]
    for k in range(4):
        A = np.array([[0.0, 1.0, 0.0], [0.0, 0.0, 1.0], [-KI[k], -KP[k], -KD[k]]])  # (int e, e, e_dot)
        want = np.array([(expm(A * t) @ np.array([0.0, e0[k], r.qd_ref[0, k] - r.qd[0, k]]))[1] for t in r.t])
        np.testing.assert_allclose(r.e[:, k], want, rtol=0, atol=1e-8, err_msg=f"joint {k + 1}")
    assert abs(r.metrics["max_abs_e_rad"][2] - 0.02) < 1e-12  # the quill's initial error, m


def test_digital_controller_converges_to_the_continuous_one():
    base = scara4_doc(simulation={"method": "rk4", "dt": 0.0005, "t_end": 0.5, "output_dt": 0.01})
    cont = scarapid.load_scenario(base).run()
    gaps = []
    for Ts in (0.002, 0.001):
        digital = scarapid.load_scenario(base, {"controller.sample_time_s": Ts}).run()
        gaps.append(np.max(np.abs(digital.q - cont.q)))
    # first order in T_s: measured 4.4e-3 and 2.2e-3 rad at 2 and 1 ms (ratio 0.494)
    assert 0.4 < gaps[1] / gaps[0] < 0.6 and gaps[1] < 5e-3


def test_per_joint_keys_of_the_wrong_length_are_refused():
    with pytest.raises(ParameterError, match=r"\[controller\] kp_per_s2: 2 value\(s\) given; the arm has 4 joints "
                                             r"\(shoulder, elbow, quill, wrist\)"):
        scarapid.load_scenario(scara4_doc(), {"controller.kp_per_s2": [400.0, 400.0]})
    with pytest.raises(ParameterError, match=r"\[friction\] coulomb_Nm: 3 value\(s\) given; the arm has 4"):
        scarapid.load_scenario(scara4_doc(friction={"coulomb_Nm": [1.0, 1.0, 1.0]}))
    with pytest.raises(ParameterError, match=r"\[controller\] K must be 4 x 12"):
        scarapid.load_scenario(scara4_doc(controller={"kind": "pid", "K": [[1.0] * 6] * 2}))
    with pytest.raises(ParameterError, match=r"\[reference\] position_m: .* give q_rad"):
        scarapid.load_scenario(scara4_doc(reference={"kind": "hold", "position_m": [0.4, 0.2]}))
    with pytest.raises(ParameterError, match=r"kind = 'drive_pid' is Zhang's drive of two joints"):
        scarapid.load_scenario(scara4_doc(controller={"kind": "drive_pid", "J_m_kg_m2": 1e-4, "gear_ratio": 100.0,
                                                      "KP": [1.0] * 2, "KI": [1.0] * 2,
                                                      "KD": [1.0] * 2}))
    with pytest.raises(ParameterError, match=r"design = 'pole_placement' is derived for two-joint arms"):
        scarapid.load_scenario(scara4_doc(controller={"kind": "pid", "design": "pole_placement", "p_per_s": [5.0] * 2,
                                                      "zeta": [1.0] * 2, "omega_n_rad_s": [10.0] * 2}))


def test_pid_with_friction_limits_and_a_uniform_default():
    doc = scara4_doc(controller={"kind": "pid", "KP": [800.0, 400.0, 5000.0, 20.0], "KI": [100.0, 50.0, 500.0, 2.0],
                                 "KD": [80.0, 40.0, 300.0, 2.0]},
                     friction={"coulomb_Nm": [1.5, 0.8, 5.0, 0.1]},
                     actuator={"torque_limit_Nm": [300.0, 150.0, 400.0, 10.0]})
    r = scarapid.load_scenario(doc).run()
    assert np.all(np.isfinite(r.q))
    assert np.all(np.max(np.abs(r.tau), axis=0) <= np.array([300.0, 150.0, 400.0, 10.0]) + 1e-12)
    assert len(r.metrics["max_abs_e_rad"]) == len(r.metrics["saturated_fraction"]) == 4
