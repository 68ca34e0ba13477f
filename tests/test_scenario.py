"""Scenarios: strict loading, each component kind against an independent fact, run_batch = run.

Independent facts used: energy conservation of the free arm, exact tracking
of computed torque with the plant's own model, the square wave's switch times
and values, restarts at the switches equal to separate runs chained by hand,
the Riccati design of the ``ngamsom design`` command, Eq. 29 typed by hand,
and the payload law evaluated in NumPy.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

import scarapid
from scarapid import ParameterError
from scarapid.scenario import core

EXAMPLES = sorted((Path(__file__).parent.parent / "examples").glob("*.toml"))


def zhang_move(**sections):
    """The Zhang arm, path and payload with another controller, adaptive and tight."""
    base = scarapid.load_scenario("zhang").to_mapping()
    doc = {k: base[k] for k in ("arm", "reference", "payload")}
    doc["simulation"] = {"method": "dopri5", "rtol": 1e-11, "atol": 1e-13, "t_end": 1.0}
    doc.update(sections)
    return scarapid.load_scenario(doc)


def test_every_preset_loads_and_round_trips():
    assert {"zhang", "ngamsom-case1", "ngamsom-case2"} <= set(scarapid.presets())
    for name in scarapid.presets():
        sc = scarapid.load_scenario(name)
        again = scarapid.Scenario.from_mapping(sc.to_mapping(), name=name)
        assert again == sc and again.plan.rhs == sc.plan.rhs
        np.testing.assert_array_equal(again.plan.p, sc.plan.p)


@pytest.mark.parametrize(
    ("overrides", "match"),
    [
        ({"arm.mass1": 1.0}, r"\[arm\]: unknown key 'mass1'"),
        ({"bogus.key": 1.0}, r"unknown scenario section \[bogus\]"),
        ({"controller.kind": "smc", "controller.lamda1": 99.0}, r"\[controller\]: unknown key 'lamda1'"),
        ({"controller.kind": "pid_typo"}, r"\[controller\] kind must be one of"),
        ({"payload.mean_kg": [1.0]}, r"\[payload\] mean_kg must be a number"),
        ({"reference.amplitude_rad": "1.0"}, r"\[reference\] amplitude_rad must be a list of numbers, one per joint"),
        ({"reference.amplitude_rad": [1.0, 2.0, 3.0]}, r"amplitude_rad: 3 value\(s\) given; the arm has 2 joints"),
        ({"simulation.method": "euler"}, r"\[simulation\] method must be one of"),
        ({"simulation.rtol": -1e-9}, r"\[simulation\] rtol must be > 0"),
        ({"simulation.max_steps": 0.5}, r"\[simulation\] max_steps must be an integer"),
        ({"disturbance.initial_sign": [1, 0]}, r"\[disturbance\] initial_sign must be \+1 or -1"),
        ({"disturbance.period_s": [0.0, 1.0]}, r"\[disturbance\] period_s must be > 0 s"),
        ({"payload.amplitude_kg": 5.0}, r"amplitude_kg = 5 kg exceeds mean_kg"),
        ({"arm.m1": -1.0}, r"\[arm\]: m1 .* must be > 0 kg"),
        ({"initial.q_rad": [0.0, float("nan")]}, r"\[initial\] q_rad\[1\] must be finite"),
        ({"requirement.band_rad": 0.0}, r"\[requirement\] band_rad must be > 0 rad"),
        ({"simulation.output_dt": 0.3}, r"t_end = 20 s must be a whole number of \[simulation\] output_dt"),
        ({"simulation.t_end": 1e9}, r"would need .* GiB"),
    ],
)
def test_strict_loading_names_the_key(overrides, match):
    with pytest.raises(ParameterError, match=match):
        scarapid.load_scenario("ngamsom-case1", overrides)


def test_kind_specific_keys_and_kind_switching():
    sc = scarapid.load_scenario("ngamsom-case1")
    smc = sc.with_({"controller.kind": "smc", "controller.lambda_per_s": [12.0, 12.0]})
    assert smc.controller.kind == "smc" and smc.controller.lambda_per_s == (12.0, 12.0)
    assert smc.rhs == "ngamsom_sinusoid_smc_rhs"
    with pytest.raises(ParameterError, match="needs exactly one of K, KP/KI/KD or design"):
        sc.with_({"controller.KP": [1.0, 1.0]})  # K already given
    assert sc.with_({"controller.K[0][1]": 1.5}).controller.K[0][1] == 1.5  # one entry of the matrix


def test_computed_torque_with_the_exact_model_tracks_any_reference_exactly():
    """Zero initial error and the plant's own model: the error stays at the integrator's tolerance."""
    ctc = {"kind": "ctc", "estimate": "exact"}
    cases = [
        zhang_move(controller=ctc),
        scarapid.load_scenario("ngamsom-case2", {"controller.kind": "ctc", "controller.estimate": "exact",
                                                 "disturbance.kind": "none", "initial.error_rad": [0.0, 0.0],
                                                 "simulation.t_end": 5.0}),
        zhang_move(controller=ctc, reference={"kind": "hold", "position_m": [0.3, 0.3]}, arm={"model": "ngamsom"}),
    ]
    for sc in cases:
        r = sc.run()
        assert np.max(np.abs(r.e)) < 1e-8, (sc.rhs, np.max(np.abs(r.e)))


def test_free_arm_without_damping_conserves_energy():
    sc = zhang_move(controller={"kind": "none"}, reference={"kind": "hold", "q_rad": [0.3, 1.1]},
                    initial={"q_rad": [0.3, 1.1], "qd_rad_s": [2.0, -1.5]})
    r = sc.run()
    arm = sc.arm.with_params(m_p=sc.payload.mass_kg)
    T, V = arm.energy(r.q, r.qd)
    E = T + V
    assert np.max(np.abs(E - E[0])) / E[0] < 1e-9
    np.testing.assert_array_equal(r.tau, 0.0)


def test_square_wave_switches_are_breakpoints_with_the_right_values():
    sc = scarapid.load_scenario("ngamsom-case1", {"disturbance.initial_sign": [1, -1], "simulation.t_end": 2.0})
    plan = sc.plan
    half = np.pi / 10
    np.testing.assert_allclose(plan.breaks, half * np.arange(1, 7), rtol=1e-15)
    k = np.arange(plan.u.shape[0])
    np.testing.assert_array_equal(plan.u, 5.0 * np.column_stack([(-1.0) ** k, -((-1.0) ** k)]))
    r = sc.run()
    seg = np.searchsorted(plan.breaks, r.t, side="right")
    np.testing.assert_array_equal(r.disturbance, plan.u[seg])


def test_restarts_at_the_switches_equal_separate_runs_chained_by_hand():
    sc = scarapid.load_scenario("ngamsom-case2", {"simulation.t_end": 1.0, "simulation.output_dt": 0.01})
    plan = sc.plan
    whole = sc.run().x
    edges = np.concatenate([[0.0], plan.breaks, [1.0]])
    x = plan.x0
    for s in range(edges.size - 1):
        seg = scarapid.simulate(plan.rhs, [edges[s], edges[s + 1]], x, plan.p, u=plan.u[s], options=plan.options)
        x = seg.x[-1]
    np.testing.assert_allclose(x, whole[-1], rtol=0, atol=1e-12)


def test_riccati_design_on_the_ngamsom_preset_is_the_ngamsom_design_command():
    from scarapid.ngamsom import design

    sc = scarapid.load_scenario("ngamsom-case1", {"controller.K": None, "controller.design": "riccati",
                                                  "controller.rho": 3.0, "controller.eta": 90.0})
    got = sc.controller.gain(sc)
    want = design.design(3.0, 90.0, data="derived").K
    np.testing.assert_allclose(got, want, rtol=1e-7, atol=1e-9 * np.abs(want).max())


def test_pole_placement_is_eq29_on_the_arm_own_inertia():
    sc = scarapid.load_scenario("ngamsom-case2", {"controller.K": None, "controller.design": "pole_placement",
                                                  "controller.p_per_s": [30, 30], "controller.zeta": [0.9, 0.9],
                                                  "controller.omega_n_rad_s": [20, 20]})
    a = sc.arm.params
    mp = 1.035
    q2 = sc.reference_at([0.0])["q_d"][0][1]
    a1 = a["m1"] * a["Lc1"] ** 2 + (a["m2"] + mp) * a["L1"] ** 2 + a["I1"]  # Ngamsom Eq. 1, typed
    a2 = a["m2"] * a["Lc2"] ** 2 + mp * a["L2"] ** 2 + a["I2"] + 0.005 * mp
    a3 = a["L1"] * (a["m2"] * a["Lc2"] + mp * a["L2"])
    J = np.array([a1 + a2 + 2 * a3 * np.cos(q2), a2])
    K = sc.controller.gain(sc)
    np.testing.assert_allclose(-K[:, 2:4].diagonal(), (400 + 2 * 0.9 * 20 * 30) * J, rtol=1e-12)  # K_P
    np.testing.assert_allclose(-K[:, 0:2].diagonal(), 400 * 30 * J, rtol=1e-12)  # K_I
    np.testing.assert_allclose(-K[:, 4:6].diagonal(), (2 * 0.9 * 20 + 30) * J, rtol=1e-12)  # K_D (B = 0)


def test_payload_law_and_inertia_rule():
    sc = scarapid.load_scenario("ngamsom-case1", {"payload.phase_rad": 0.3, "simulation.t_end": 7.0})
    r = sc.run()
    want = 1.035 + 1.035 * np.sin(r.t + 0.3)
    np.testing.assert_allclose(r.payload, want, rtol=1e-15, atol=1e-15)
    np.testing.assert_allclose(r.payload_inertia, 0.005 * want, rtol=1e-15, atol=1e-17)  # the model's rule


def test_initial_state_kinds():
    on_ref = scarapid.load_scenario("zhang").run()
    np.testing.assert_array_equal(on_ref.e[0], 0.0)
    c1 = scarapid.load_scenario("ngamsom-case1", {"simulation.t_end": 7.0}).run()
    np.testing.assert_allclose(c1.q[0], [1.5, -1.5], atol=1e-15)
    c2 = scarapid.load_scenario("ngamsom-case2", {"simulation.t_end": 7.0}).run()
    np.testing.assert_array_equal(c2.x[0, 2:4], [0.05, 0.05])  # the error state itself
    np.testing.assert_allclose(c2.e[0], [0.05, 0.05], rtol=1e-14)


def test_requirement_criteria_recomputed_by_hand():
    r = scarapid.load_scenario("ngamsom-case2", {"requirement.torque_max_Nm": 10.0}).run()
    m = r.metrics
    after = r.t > 6.0
    assert m["requirement"]["band"] == bool(np.all(np.abs(r.e[after]) <= 0.02))
    assert m["requirement"]["torque"] == bool(np.all(np.abs(r.tau) <= 10.0))
    assert m["requirement_met"] == (m["requirement"]["band"] and m["requirement"]["torque"])
    np.testing.assert_array_equal(m["max_abs_tau_Nm"], np.abs(r.tau).max(0))
    inside = np.all(np.abs(r.e) <= 0.02, axis=1)
    first = int(np.flatnonzero(~inside)[-1]) + 1
    assert m["t_enter_band_s"] == r.t[first] and np.all(inside[first:])


def test_run_batch_equals_separate_runs_bitwise_in_one_compiled_batch(monkeypatch):
    sc = scarapid.load_scenario("zhang")
    m3 = np.linspace(0.0, 6.0, 1000)
    calls = []
    real = core.simulate_batch
    monkeypatch.setattr(core, "simulate_batch", lambda *a, **k: calls.append(1) or real(*a, **k))
    batch = scarapid.run_batch(sc, {"payload.mass_kg": m3}, n_threads=2)
    assert len(calls) == 1  # one compiled batch (its loop releases the GIL: tests/test_integrators.py)
    monkeypatch.setattr(core, "simulate_batch", real)
    for i in range(0, 1000, 1):
        one = sc.with_({"payload.mass_kg": m3[i]}).run()
        assert one.metrics == batch[i].metrics
        np.testing.assert_array_equal(one.x, batch[i].x)
        np.testing.assert_array_equal(one.tau, batch[i].tau)


def test_run_batch_groups_different_kernels_and_flags_failures():
    sc = scarapid.load_scenario("ngamsom-case2", {"simulation.t_end": 7.0})
    # a gain of 1e9 makes the loop stiff beyond dopri5: a step budget makes it fail at once (unbudgeted it
    # takes 4.7e6 steps to diverge)
    res = scarapid.run_batch(sc, [{}, {"controller.kind": "smc"},
                                  {"controller.K[0][0]": 1e9, "simulation.max_steps": 20_000}])
    assert res.results[0].rhs != res.results[1].rhs
    assert list(res.status != 0) == [False, False, True] and 2 in res.failures
    assert not res[2].ok and res.metrics["requirement_met"][2] is False
    with pytest.raises(ParameterError, match="variations is empty"):
        scarapid.run_batch(sc, [])
    with pytest.raises(ParameterError, match="same number of values"):
        scarapid.run_batch(sc, {"payload.mean_kg": [1.0, 1.1], "payload.amplitude_kg": [0.5]})


def test_result_is_json_safe_and_plots():
    import json

    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    r = scarapid.load_scenario("zhang").run()
    d = json.loads(json.dumps(r.to_dict(signals=True), allow_nan=False))
    assert d["digest"] == scarapid.DIGEST and len(d["signals"]["t_s"]) == r.t.size
    assert "zhang" in repr(r) and "mm" in repr(r)
    axes = r.plot()
    assert all(ax.get_xlabel() == "time t [s]" for ax in axes) and "N m" in axes[1].get_ylabel()
    plt.close(axes[0].figure)


@pytest.mark.parametrize("path", EXAMPLES, ids=[p.stem for p in EXAMPLES])
def test_example_runs_from_the_command_line_and_meets_its_requirement(path, capsys):
    import json

    from scarapid.cli import main

    assert main(["run", str(path), "--json"]) == 0
    d = json.loads(capsys.readouterr().out)
    assert set(d) == {"metrics", "scenario", "digest", "controller"} and d["digest"] == scarapid.DIGEST
    # the gains the run used, by the law's parameter names, each with its unit
    sc = scarapid.load_scenario(path)
    assert d["controller"]["kind"] == sc.controller.kind
    assert {k: v["value"] for k, v in d["controller"]["params"].items()} == pytest.approx(sc.controller.params(sc))
    assert d["metrics"]["requirement_met"] is True, d["metrics"]["requirement"]


def test_the_cross_combinations_run():
    names = {p.stem for p in EXAMPLES}
    assert {"ngamsom_robust_pid_on_adept550", "zhang_pole_placement_on_ngamsom", "sliding_mode_on_zhang_move",
            "computed_torque_on_zhang_move"} <= names


def test_the_families_register_their_kinds_in_order_of_definition():
    import inspect

    from scarapid.scenario.base import Controller, Disturbance, Family, Payload, Reference
    from scarapid.scenario.controller import Pid, Sampling

    assert list(Reference.kinds()) == ["lspb", "sinusoid", "hold", "quintic", "scurve", "path", "adept_cycle"]
    assert list(Controller.kinds()) == ["pid", "drive_pid", "smc", "ctc", "none", "pid_ff", "custom"]
    assert list(Payload.kinds()) == ["constant", "sinusoid"]
    assert list(Disturbance.kinds()) == ["none", "constant", "square"]
    assert Sampling not in Controller.kinds().values()  # the shared keys are no kind
    assert inspect.getdoc(Pid.params) == inspect.getdoc(Controller.params)  # the contract, written once

    class Thing(Family):
        section = "thing"

    class One(Thing):
        kind = "one"

    assert dict(Thing.kinds()) == {"one": One} and "one" not in Controller.kinds()
    with pytest.raises(TypeError, match="kind 'one' is defined twice"):

        class Again(Thing):
            kind = "one"


def test_the_old_components_path_warns_and_finds_the_new_homes():
    import importlib
    import sys

    from scarapid.scenario import format as scenario_format
    from scarapid.scenario.controller import Pid
    from scarapid.scenario.reference import Lspb

    sys.modules.pop("scarapid.scenario.components", None)
    with pytest.warns(DeprecationWarning, match="scarapid.scenario.components is deprecated"):
        old = importlib.import_module("scarapid.scenario.components")
    assert old.Pid is Pid and old.Lspb is Lspb and old.format_table is scenario_format.format_table
