"""Digital control, actuator limits, friction and sensors against independent facts.

Independent facts used: first-order convergence of a zero-order hold to the
continuous loop, python-control's discretisation of the continuous PID,
exact saturation, the clamp rule evaluated on the generated right-hand side,
energy dissipation by friction, the analytic stop time of a single joint
under Coulomb friction, the noise's standard deviation and the encoder's
resolution.
"""

from __future__ import annotations

import numpy as np
import pytest

import scarapid
from scarapid import ParameterError
from scarapid.kernels import evaluate
from scarapid.scenario.loops import closed_loop_entry


def test_sampling_converges_to_the_continuous_loop_at_first_order():
    cont = scarapid.load_scenario("zhang", {"simulation.method": "dopri5"}).run()
    gaps = []
    for Ts in (1e-3, 5e-4, 2.5e-4):
        r = scarapid.load_scenario("zhang", {"simulation.method": "dopri5", "controller.sample_time_s": Ts}).run()
        gaps.append(np.max(np.abs(r.q - cont.q)))
    orders = np.log2(np.array(gaps[:-1]) / np.array(gaps[1:]))
    assert np.all((orders >= 0.8) & (orders <= 1.3)), orders


@pytest.mark.parametrize(
    ("discretization", "method", "Tf"),
    [("backward_euler", "backward_diff", 0.0), ("backward_euler", "backward_diff", 0.004),
     ("tustin", "tustin", 0.0), ("tustin", "tustin", 0.003), ("forward_euler", "euler", 0.005)],
)
def test_discrete_pid_equals_python_control_sample_system(discretization, method, Tf):
    """The controller step alone, fed an error sequence, against the discretised C(s) = KP + KI/s + KD s/(Tf s+1)."""
    import control

    Ts, KP, KI, KD = 1e-3, 40.0, 300.0, 2.5
    sc = scarapid.load_scenario("ngamsom-case2", {
        "reference.kind": "hold", "reference.q_rad": [0.3, 1.2], "controller.K": None, "controller.KP": [KP, KP],
        "controller.KI": [KI, KI], "controller.KD": [KD, KD], "controller.sample_time_s": Ts,
        "controller.discretization": discretization, "controller.derivative_filter_s": Tf,
        "simulation.t_end": 0.1})
    step = closed_loop_entry(sc.plan.rhs)["step"]
    n = 200
    rng = np.random.default_rng(3)
    e = np.cumsum(rng.standard_normal(n)) * 1e-3
    e[0] = 0.0  # zero initial state on both sides
    r = np.array([0.3, 1.2])
    m = np.zeros(12)
    m[4:6] = r  # the last measurement of a zero error
    p = sc.plan.p.reshape(1, -1)
    tau = np.empty(n)
    for k in range(n):
        y = r - np.array([e[k], 2 * e[k]])
        out, m_next = evaluate(step, np.array([[k * Ts]]), y.reshape(1, -1), m.reshape(1, -1), p)
        tau[k], m = out[0, 0], m_next[0]
    if Tf > 0:
        s = control.tf("s")
        Cd = control.sample_system(KP + KI / s + KD * s / (Tf * s + 1), Ts, method=method)
    else:  # KD s is improper: substitute the discrete s by hand
        z = control.tf([1, 0], [1], Ts)
        sd = {"backward_diff": (z - 1) / (Ts * z), "tustin": 2 / Ts * (z - 1) / (z + 1)}[method]
        Cd = KP + KI / sd + KD * sd
    want = control.forced_response(Cd, T=np.arange(n) * Ts, U=e).outputs
    np.testing.assert_allclose(tau, want, rtol=1e-10, atol=1e-10 * np.max(np.abs(want)))


def test_saturation_is_exact_at_every_state_and_output():
    sc = scarapid.load_scenario("zhang", {"actuator.torque_limit_Nm": [1.5, 0.8]})
    r = sc.run()
    assert np.all(np.abs(r.tau) <= [1.5, 0.8]) and np.any(np.abs(r.tau) == 1.5)
    assert r.metrics["saturated_fraction"][0] == np.mean(np.abs(r.tau[:, 0]) == 1.5) > 0
    # any state an integrator may visit: the generated torque never exceeds the limit
    out = closed_loop_entry(sc.plan.rhs)["outputs"]
    rng = np.random.default_rng(1)
    n = 100_000
    X = np.column_stack([rng.uniform(0, 3, (n, 2)), rng.uniform(-50, 50, (n, 2)), rng.uniform(-10, 10, (n, 2))])
    tau = evaluate(out, rng.uniform(0, 1, (n, 1)), X, np.zeros((1, 2)), sc.plan.p.reshape(1, -1))[2]
    assert np.max(np.abs(tau[:, 0])) == 1.5 and np.max(np.abs(tau[:, 1])) == 0.8
    digital = sc.with_({"controller.sample_time_s": 1e-3}).run()
    assert np.all(np.abs(digital.tau) <= [1.5, 0.8])


def test_clamp_never_integrates_into_saturation():
    sc = scarapid.load_scenario("ngamsom-case1", {"actuator.torque_limit_Nm": [20.0, 20.0],
                                                  "actuator.anti_windup": "clamp",
                                                  "simulation.t_end": 3.0})
    r = sc.run()
    xdot = evaluate(sc.plan.rhs, r.t.reshape(-1, 1), r.x, r.disturbance, sc.plan.p.reshape(1, -1))[0]
    K = sc.controller.gain(sc)
    tau_cmd = -r.x @ K.T
    sat = np.abs(r.tau) == 20.0
    d = -np.diag(K[:, 0:2])  # d tau_i / d xi_i
    pushing = sat & (d * r.e * tau_cmd > 0)
    assert pushing.sum() > 100  # the test sees saturation in the pushing direction
    np.testing.assert_array_equal(xdot[:, 0:2][pushing], 0.0)  # the integral is frozen there
    np.testing.assert_array_equal(xdot[:, 0:2][~sat], r.x[:, 2:4][~sat])  # and integrates e elsewhere
    plain = scarapid.load_scenario("ngamsom-case1", {"actuator.torque_limit_Nm": [20.0, 20.0],
                                                     "simulation.t_end": 3.0}).run()
    assert np.max(np.abs(r.x[:, 0:2])) < np.max(np.abs(plain.x[:, 0:2]))  # less windup than without


def test_coulomb_friction_dissipates_energy():
    sc = scarapid.load_scenario("zhang", {
        "controller.kind": "none", "reference.kind": "hold", "reference.q_rad": [0.3, 1.1],
        "initial.q_rad": [0.3, 1.1], "initial.qd_rad_s": [3.0, -2.0], "friction.coulomb_Nm": [0.8, 0.4],
        "friction.stribeck_Nm": [0.3, 0.2], "simulation.method": "dopri5", "simulation.rtol": 1e-10,
        "simulation.atol": 1e-12, "simulation.t_end": 2.0})
    r = sc.run()
    T, V = sc.arm.with_params(m_p=sc.payload.mass_kg).energy(r.q, r.qd)
    E = T + V
    assert np.all(np.diff(E) <= 1e-9 * E[0]) and E[-1] < 0.5 * E[0]


def test_single_joint_stops_at_the_coulomb_time():
    """Link 2's mass at the elbow (Lc2 = 0), no Coriolis: link 2 keeps its absolute angle (qdd2 = -qdd1)
    and joint 1 decelerates at F_c / (M_11 - M_12), so it stops after omega_0 (M_11 - M_12) / F_c."""
    w0, Fc, eps = 2.0, 1.0, 1e-4
    sc = scarapid.load_scenario("ngamsom-case1", {
        "arm.Lc2": 0.0, "controller.kind": "none", "disturbance.kind": "none", "payload.kind": "constant",
        "payload.mass_kg": 0.0,
        "reference.kind": "hold", "reference.q_rad": [0.0, 0.5], "initial.q_rad": [0.0, 0.5],
        "initial.qd_rad_s": [w0, 0.0], "friction.coulomb_Nm": [Fc, 0.0], "friction.smoothing_rad_s": eps,
        "simulation.method": "dopri5", "simulation.rtol": 1e-9, "simulation.atol": 1e-12, "simulation.t_end": 2.0,
        "simulation.output_dt": 1e-4})
    M = sc.arm.with_params(m_p=0.0).mass_matrix([0.0, 0.5])
    r = sc.run()
    np.testing.assert_allclose(r.qd[:, 0] + r.qd[:, 1], w0, atol=1e-6)  # link 2 does not turn
    t_stop = r.t[np.argmax(r.qd[:, 0] < 10 * eps)]
    assert t_stop == pytest.approx(w0 * (M[0, 0] - M[0, 1]) / Fc, rel=2e-3)


def test_noise_is_reproducible_and_has_its_standard_deviation():
    base = {"reference.kind": "hold", "reference.q_rad": [0.3, 1.1], "controller.sample_time_s": 1e-3,
            "sensor.noise_std_rad": 2e-4, "sensor.seed": 7, "simulation.method": "dopri5", "simulation.t_end": 100.0,
            "simulation.output_dt": 5e-4, "requirement.e_tf_max_mm": None}
    hold = {k: v for k, v in scarapid.load_scenario("zhang").to_mapping().items() if k != "requirement"}
    sc = scarapid.load_scenario(hold, base)
    r = sc.run()
    half = np.arange(1, r.t.size, 2)  # half-way between samples: the last measurement is that of t - 0.5 ms
    noise = r.q_meas[half] - r.q[half - 1]
    assert noise.shape[0] == 100_000
    assert np.std(noise, axis=0) == pytest.approx([2e-4, 2e-4], rel=0.05)
    batch = scarapid.run_batch(sc.with_({"simulation.t_end": 1.0}), [{"sensor.seed": s} for s in (7, 8, 7)],
                               n_threads=2)
    one = sc.with_({"simulation.t_end": 1.0}).run()
    np.testing.assert_array_equal(batch[0].x, one.x)
    np.testing.assert_array_equal(batch[2].x, one.x)
    assert not np.array_equal(batch[1].x, one.x)
    reordered = scarapid.run_batch(sc.with_({"simulation.t_end": 1.0}), [{"sensor.seed": s} for s in (8, 7)],
                                   n_threads=1)
    np.testing.assert_array_equal(reordered[1].x, one.x)


def test_measured_angles_are_whole_encoder_counts():
    counts = [4096, 1000]
    sc = scarapid.load_scenario("zhang", {"controller.sample_time_s": 1e-3, "sensor.encoder_counts_per_rev": counts})
    r = sc.run()
    steps = r.q_meas * np.array(counts) / (2 * np.pi)
    np.testing.assert_allclose(steps, np.round(steps), rtol=0, atol=1e-9)


@pytest.mark.parametrize(
    ("overrides", "match"),
    [
        ({"actuator.torque_limit_Nm": [-1.0, 1.0]}, r"\[actuator\] torque_limit_Nm must be > 0"),
        ({"controller.sample_time_s": 0.0}, r"\[controller\] sample_time_s must be > 0"),
        ({"controller.sample_time_s": 2.0}, r"sample_time_s = 2 s is longer than the horizon"),
        ({"controller.delay_samples": 1}, r"delay_samples needs a digital controller"),
        ({"controller.sample_time_s": 1e-3, "sensor.encoder_counts_per_rev": [0, 4096]}, r"must be >= 1"),
        ({"sensor.noise_std_rad": 1e-4}, r"\[sensor\] quantisation and noise need a digital controller"),
        ({"actuator.rate_limit_Nm_per_s": [10.0, 10.0]}, r"rate_limit_Nm_per_s needs a digital controller"),
        ({"controller.sample_time_s": 1.5e-3}, r"must be a whole number of \[simulation\] dt"),
        ({"controller.formulation": "II", "actuator.torque_limit_Nm": [2.0, 2.0]}, r"formulation 'II'"),
        ({"friction.smoothing_rad_s": 0.0}, r"\[friction\] smoothing_rad_s must be > 0"),
    ],
)
def test_bad_digital_and_actuator_input_names_the_key(overrides, match):
    with pytest.raises(ParameterError, match=match):
        scarapid.load_scenario("zhang", overrides)


def test_rate_limit_and_delay():
    base = {"controller.sample_time_s": 1e-3, "actuator.rate_limit_Nm_per_s": [50.0, 50.0]}
    r = scarapid.load_scenario("zhang", base).run()
    assert np.max(np.abs(np.diff(r.tau, axis=0))) <= 50.0 * 1e-3 * (1 + 1e-12)
    fresh = scarapid.load_scenario("zhang", {"controller.sample_time_s": 1e-3}).run()
    late = scarapid.load_scenario("zhang", {"controller.sample_time_s": 1e-3, "controller.delay_samples": 1}).run()
    np.testing.assert_array_equal(late.tau[0], 0.0)  # nothing computed before t = 0 to apply
    assert late.metrics["J_mm2"] != fresh.metrics["J_mm2"]
