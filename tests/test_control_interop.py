"""python-control interop: TimeResponseData round trips, linearisations against finite differences of the
compiled kernels, the arm as a NonlinearIOSystem against the compiled closed loop, tables and to_dict."""

from __future__ import annotations

import importlib
import inspect
import json
import pkgutil
import sys
import time

import control as ct
import numpy as np
import pytest

import scarapid
from scarapid import _progress
from scarapid.control import arm_system, closed_loop_linearization
from scarapid.errors import MissingDependencyError, ParameterError
from scarapid.kernels import evaluate
from scarapid.scenario.linear import tracking_state
from scarapid.scenario.loops import closed_loop_entry


@pytest.fixture(scope="module")
def zhang_run():
    return scarapid.load_scenario("zhang").run()


def test_simulation_result_round_trip():
    arm = scarapid.model("zhang")
    t = np.linspace(0.0, 1.0, 101)
    tau = [[0.4, -0.1], [0.0, 0.2]]
    res = arm.simulate(t, [0.3, 1.1, 0.0, 0.0], tau=tau, breakpoints=[0.5])
    resp = res.to_control()
    assert isinstance(resp, ct.TimeResponseData)
    assert resp.states.shape == (4, 101) and resp.outputs.shape == (4, 101) and resp.inputs.shape == (2, 101)
    np.testing.assert_array_equal(resp.states, res.x.T)
    np.testing.assert_array_equal(resp.time, res.t)
    assert resp.state_labels == ["beta1", "beta2", "beta1_dot", "beta2_dot"] and resp.input_labels == ["tau1", "tau2"]
    # the input at the output times: the first segment before 0.5 s, the second from it on
    np.testing.assert_array_equal(resp.inputs[:, t < 0.5], np.repeat([[0.4], [-0.1]], np.count_nonzero(t < 0.5), 1))
    np.testing.assert_array_equal(resp.inputs[:, t >= 0.5], np.repeat([[0.0], [0.2]], np.count_nonzero(t >= 0.5), 1))
    # python-control's own methods work on it
    df = resp.to_pandas()
    assert list(df.columns[:3]) == ["time", "tau1", "tau2"] and len(df) == 101
    np.testing.assert_array_equal(df["beta2_dot"].to_numpy(), res.x[:, 3])
    time_, outputs = resp  # a TimeResponseData unpacks as (time, outputs)
    np.testing.assert_array_equal(outputs, res.x.T)


def test_scenario_result_round_trip(zhang_run):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    r = zhang_run
    resp = r.to_control()
    n = r.t.size
    assert resp.outputs.shape == (13, n) and resp.states.shape == (6, n) and resp.inputs.shape == (2, n)
    assert resp.output_labels == ["q1", "q2", "qd1", "qd2", "q_ref1", "q_ref2", "e1", "e2", "tau1", "tau2",
                                  "tip_x", "tip_y", "m_p"]
    assert resp.input_labels == ["T_d1", "T_d2"] and resp.state_labels == r.state_names
    label = resp.output_labels
    np.testing.assert_array_equal(resp.outputs[label.index("e2")], r.e[:, 1])
    np.testing.assert_array_equal(resp.outputs[label.index("tau1")], r.tau[:, 0])
    np.testing.assert_array_equal(resp.outputs[label.index("tip_y")], r.tip[:, 1])
    np.testing.assert_array_equal(resp.states, r.x.T)
    # python-control's tools on it: a table, a plot, step metrics of one output
    assert resp.to_pandas().shape == (n, 1 + 2 + 13 + 6)
    cplt = resp.plot()
    assert cplt.axes.size >= 13
    plt.close("all")
    info = ct.step_info(resp.outputs[label.index("q1")], resp.time)
    assert np.isfinite(info["SettlingTime"])


def test_scenario_result_to_pandas_has_units(zhang_run):
    df = zhang_run.to_pandas()
    assert df.index.name == "t_s" and {"q1_rad", "qd2_rad_s", "tau1_Nm", "tip_x_m", "m_p_kg", "T_d2_Nm"} <= set(df)
    np.testing.assert_array_equal(df["e1_rad"].to_numpy(), zhang_run.e[:, 0])


def test_batch_to_pandas_one_row_per_run():
    sc = scarapid.load_scenario("zhang")
    b = scarapid.run_batch(sc, {"payload.mass_kg": [1.0, 2.0, 3.0]}, signals=False)
    df = b.to_pandas()
    assert len(df) == 3 and {"e_tf_mm", "J_mm2", "max_abs_tau_Nm_1", "max_abs_tau_Nm_2", "requirement_e_tf"} <= set(df)
    np.testing.assert_array_equal(df["J_mm2"].to_numpy(), b.metrics["J_mm2"])


def test_batch_to_pandas_has_the_gains_each_run_used_with_units():
    sc = scarapid.load_scenario("zhang")
    b = scarapid.run_batch(sc, {"controller.KP": [[5.0, 6.0], [7.0, 8.0]]}, signals=False)
    df = b.to_pandas()
    np.testing.assert_array_equal(df["controller.KP1"], [5.0, 7.0])  # the rows given
    np.testing.assert_array_equal(df["controller.KP2"], [6.0, 8.0])
    np.testing.assert_array_equal(df["controller.KI1"], [72.997, 72.997])  # the preset's
    np.testing.assert_array_equal(df["controller.KD2"], [0.076, 0.076])
    assert df["controller.KP1"].dtype == np.float64
    assert {df.attrs["units"][f"controller.{k}"] for k in ("KP1", "KP2")} == {"N*m/rad"}
    assert df.attrs["units"]["controller.KD1"] == "N*m*s/rad" and df.attrs["units"]["controller.KI2"] == "N*m/(rad*s)"
    assert set(df.attrs["units"]) == {c for c in df if c.startswith("controller.")}
    np.testing.assert_array_equal(df["J_mm2"].to_numpy(), b.metrics["J_mm2"])  # the metrics as before
    # designed gains: each built run's own design; a run that could not be built has NaN
    design = {"controller": {"kind": "pid", "design": "pole_placement", "p_per_s": [30.0, 30.0], "zeta": [1.0, 1.0],
                             "omega_n_rad_s": [30.0, 30.0]}}
    base = scarapid.load_scenario("zhang", {**design, "arm.C1": 0.5, "arm.C2": 0.5})  # B_eff = C_k: K_D <= 0 possible
    rows = [{"payload.mass_kg": 0.5}, {"controller.omega_n_rad_s": [0.1, 0.1], "controller.p_per_s": [0.01, 0.01]},
            {"payload.mass_kg": 4.0}]
    b = scarapid.run_batch(base, rows, signals=False)
    df = b.to_pandas()
    assert not b.ok[1]
    gains = [c for c in df if c.startswith("controller.")]
    assert gains and df.loc[1, gains].isna().all()
    for i in (0, 2):
        run = b.scenarios[i]
        assert {c: df.loc[i, c] for c in gains} == {f"controller.{k}": v for k, v in run.controller.params(run).items()}
    assert df.loc[0, "controller.K11"] != df.loc[2, "controller.K11"]  # designed again at each payload


def test_to_pandas_without_pandas_is_one_clear_error(monkeypatch, zhang_run):
    monkeypatch.setitem(sys.modules, "pandas", None)
    with pytest.raises(MissingDependencyError, match=r"'pandas' is not installed.*scarapid\[pandas\]"):
        zhang_run.to_pandas()


def test_to_dict_everywhere_and_never_as_dict(zhang_run):
    from scarapid.ngamsom import design as D
    from scarapid.ngamsom.simulate import run as ngamsom_run
    from scarapid.zhang import drive as DR

    arm = scarapid.model("zhang")
    sim = arm.simulate(np.linspace(0, 0.1, 11), [0.3, 1.1, 0, 0])
    batch = scarapid.simulate_batch("zhang_rhs", np.linspace(0, 0.1, 11), [0.3, 1.1, 0, 0],
                                    np.repeat(arm.p, 3, axis=0), u=[0.0, 0.0], n_threads=1)
    sc = scarapid.load_scenario("zhang")
    objects = [sim, batch, zhang_run, scarapid.run_batch(sc, {"payload.mass_kg": [1.0, 2.0]}, signals=False),
               ngamsom_run(2, "++", method="rk4"), DR.gains_of(sc), DR.drive_of(sc), sc.reference.path(),
               DR.PoleDesign.of([30, 30], [0.9, 0.9], [20, 20]), D.box("paper"), D.design(3, 90)]
    for obj in objects:
        d = obj.to_dict()
        assert isinstance(d, dict) and d, type(obj).__name__
        json.dumps(d, allow_nan=False)  # strict JSON
    assert sim.to_dict()["input_names"] == ["tau1", "tau2"] and len(sim.to_dict()["x"]) == 11
    assert len(batch.to_dict()["x"]) == 3 and "x" not in batch.to_dict(signals=False)
    # one name for it across the package
    offenders = []
    for info in pkgutil.walk_packages(scarapid.__path__, "scarapid."):
        mod = importlib.import_module(info.name)
        for name, obj in vars(mod).items():
            if inspect.isclass(obj) and obj.__module__ == mod.__name__ and hasattr(obj, "as_dict"):
                offenders.append(f"{mod.__name__}.{name}")
    assert not offenders


@pytest.mark.parametrize("name", ["zhang", "ngamsom"])
def test_arm_linearize_matches_finite_differences_of_the_compiled_dynamics(name):
    arm = scarapid.model(name, m_p=1.5)
    rng = np.random.default_rng(7)
    for _ in range(5):
        q = rng.uniform(-1.0, 1.0, 2) + np.array([0.0, 1.2])  # away from the stretched elbow
        qd, tau = rng.uniform(-2.0, 2.0, 2), rng.uniform(-3.0, 3.0, 2)
        sys_ = arm.linearize(q, qd, tau)
        assert sys_.state_labels[2:] == [f"{c}_dot" for c in arm.coordinates] and sys_.input_labels == ["tau1", "tau2"]
        x0, h = np.concatenate([q, qd]), 1e-6

        def f(x, u):
            return np.concatenate([x[2:], arm.forward_dynamics(x[:2], x[2:], u)])

        A = np.column_stack([(f(x0 + h * e, tau) - f(x0 - h * e, tau)) / (2 * h) for e in np.eye(4)])
        B = np.column_stack([(f(x0, tau + h * e) - f(x0, tau - h * e)) / (2 * h) for e in np.eye(2)])
        np.testing.assert_allclose(sys_.A, A, rtol=1e-6, atol=1e-6)
        np.testing.assert_allclose(sys_.B, B, rtol=1e-6, atol=1e-6)
        np.testing.assert_array_equal(sys_.C, np.eye(4))


@pytest.mark.parametrize("preset", ["zhang", "ngamsom-case2"])
def test_closed_loop_linearization_matches_finite_differences(preset):
    sc = scarapid.load_scenario(preset)
    times = [0.0, 0.37, 0.9]
    systems = sc.linearize(times)
    assert isinstance(systems, list) and len(systems) == 3
    rhs, p = sc.plan.rhs, sc.plan.p.reshape(1, -1)
    names = closed_loop_entry(rhs)["state_names"]
    for t, s in zip(times, systems):
        assert s.input_labels == ["T_d1", "T_d2"] and s.state_labels == names
        x0 = tracking_state(sc, t)[0]
        tt = np.array([[t]])

        def f(x, u, tt=tt):
            return evaluate(rhs, tt, x.reshape(1, -1), np.asarray(u, dtype=float).reshape(1, 2), p)[0][0]

        h = 1e-6 * np.maximum(1.0, np.abs(x0))
        A = np.column_stack([(f(x0 + hi * e, [0, 0]) - f(x0 - hi * e, [0, 0])) / (2 * hi)
                             for hi, e in zip(h, np.eye(x0.size))])
        B = np.column_stack([(f(x0, 1e-3 * e) - f(x0, -1e-3 * e)) / 2e-3 for e in np.eye(2)])
        scale = np.abs(A).max()
        np.testing.assert_allclose(s.A, A, rtol=1e-6, atol=1e-6 * scale)
        np.testing.assert_allclose(s.B, B, rtol=1e-6, atol=1e-9)


def test_the_load_study_uses_the_closed_loop_linearization():
    from scarapid.zhang import load_study as LS

    sc = scarapid.load_scenario("zhang")
    t = np.array([0.2, LS.rest_time(sc)])
    sigma = LS.max_real_eig(sc, 2.0, t)
    lin = [closed_loop_linearization(LS.with_m3(sc, 2.0), ti) for ti in t]
    np.testing.assert_array_equal(sigma, [np.linalg.eigvals(s.A).real.max() for s in lin])
    at_rest = closed_loop_linearization(sc, LS.rest_time(sc))
    assert ct.isctime(at_rest) and np.all(np.linalg.eigvals(at_rest.A).real < 0)  # stable with m3 = 2 kg


def test_a_digital_loop_is_linearised_in_discrete_time():
    """Its continuous matrices are refused; Scenario.linearize gives the sampled loop (tests/test_digital_linear.py)."""
    from scarapid.scenario.linear import jacobians

    sc = scarapid.load_scenario("zhang", {"controller.sample_time_s": 1e-3})
    with pytest.raises(ParameterError, match="digital"):
        jacobians(sc, 0.5)
    lin = sc.linearize(0.5)
    assert ct.isdtime(lin, strict=True) and lin.dt == 1e-3


def _pid_on_arm(sc, arm):
    """Ngamsom's PID T_c = -K (int e, e, e_dot), r = (sin t, cos t), as a python-control system."""
    K = np.asarray(sc.controller.gain(sc))
    ref = sc.reference

    def r(t):
        w, ph, a = np.array(ref.frequency_rad_s), np.array(ref.phase_rad), np.array(ref.amplitude_rad)
        return a * np.sin(w * t + ph), a * w * np.cos(w * t + ph)

    def upd(t, z, u, params):
        return r(t)[0] - u[0:2]

    def out(t, z, u, params):
        rr, rd = r(t)
        return -K @ np.concatenate([z, rr - u[0:2], rd - u[2:4]])

    plant = arm_system(arm)
    pid = ct.nlsys(upd, out, states=["int_e1", "int_e2"], inputs=plant.output_labels, outputs=["tau1", "tau2"],
                   name="pid")
    return ct.interconnect([plant, pid], inputs=[], outputs=plant.output_labels)


def test_arm_system_with_a_pid_equals_the_compiled_closed_loop():
    # Ngamsom's printed PID on a constant payload, no disturbance: the plant the NonlinearIOSystem models
    sc = scarapid.load_scenario("ngamsom-case2", {"payload": {"kind": "constant", "mass_kg": 1.0},
                                                  "disturbance": {"kind": "none"}, "simulation.t_end": 1.0,
                                                  "simulation.output_dt": 0.01})
    arm = scarapid.model("ngamsom", m_p=1.0)
    plant = arm_system(arm)
    assert plant.input_labels == ["tau1", "tau2"] and plant.state_labels == ["q1", "q2", "q1_dot", "q2_dot"]
    t0 = time.perf_counter()
    res = sc.run()
    t_compiled = time.perf_counter() - t0
    cl = _pid_on_arm(sc, arm)
    x0 = np.concatenate([res.q[0], res.qd[0], [0.0, 0.0]])
    t0 = time.perf_counter()
    resp = ct.input_output_response(cl, res.t, 0, x0, solve_ivp_method="RK45",
                                    solve_ivp_kwargs={"rtol": 1e-10, "atol": 1e-12})
    t_python = time.perf_counter() - t0
    assert resp.success
    np.testing.assert_allclose(resp.outputs[0:2].T, res.q, rtol=0, atol=1e-8)  # rad
    np.testing.assert_allclose(resp.outputs[2:4].T, res.qd, rtol=0, atol=1e-7)  # rad/s
    print(f"\ninput_output_response {t_python:.3f} s vs compiled Scenario.run {t_compiled:.4f} s: "
          f"{t_python / t_compiled:.0f}x")
    assert t_python > t_compiled


def test_zhang_transfer_functions_name_their_signals():
    from scarapid.zhang import drive as DR

    sc = scarapid.load_scenario("zhang")
    ref, dist = DR.transfer_functions(DR.J_eff_of(sc), DR.drive_of(sc).B_eff, DR.gains_of(sc), DR.drive_of(sc).r, 1)
    assert ref.input_labels == ["beta_d_2"] and ref.output_labels == ["beta_2"]
    assert dist.input_labels == ["d_2"] and dist.output_labels == ["theta_m_2"]
    loop = DR.loop_transfer(DR.J_eff_of(sc), DR.drive_of(sc).B_eff, DR.gains_of(sc), 0)
    assert loop.input_labels == ["e_1"] and loop.output_labels == ["theta_m_1"]
    # named signals close the loop by name: feedback of the open loop equals the reference transfer function
    closed = ct.feedback(DR.loop_transfer(DR.J_eff_of(sc), DR.drive_of(sc).B_eff, DR.gains_of(sc), 1), 1)
    np.testing.assert_allclose(np.sort_complex(closed.poles()), np.sort_complex(ref.poles()), rtol=1e-9)


def test_progress_is_silent_in_the_library(capsys):
    from scarapid.ngamsom import design as D

    assert not _progress.enabled()
    D.zgrid(np.linspace(1, 3, 5), np.linspace(1, 90, 5))
    assert capsys.readouterr().err == ""
