"""run_batch builds variations as data: each run bitwise what ``scenario.with_(overrides).run()`` gives.

The variations of a batch are built field by field from the base (no Scenario.with_ per row), their
plans reuse the pieces resolved once (time grids, the reference's path, the start state), Eq. 29
designs are computed for all rows at once, and the checked plans go to the compiled core without
being validated again. Each test compares against the general path, run one variation at a time
with every memo of the fast path emptied first, so nothing computed for the batch is reused.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

import scarapid
from scarapid.errors import ParameterError
from scarapid.kernels import declarations
from scarapid.scenario import controller as ctl
from scarapid.scenario import core
from scarapid.scenario.core import NOT_BUILT, Scenario

EXAMPLES = Path(__file__).parents[1] / "examples"

PID_DESIGN = {"controller": {"kind": "pid", "design": "pole_placement", "p_per_s": [30.0, 30.0],
                             "zeta": [1.0, 1.0], "omega_n_rad_s": [30.0, 30.0]}}


def _forget() -> None:
    """Empty every memo the fast path keeps, so that a run computes everything afresh."""
    core._INERTIA.clear()
    ctl._PLACED.clear()
    core._LAST.clear()
    for fn in (core._grid, core._start, core._reference_params, core._reference_at, core._check_path,
               core._check_samples, core._arm_params, core._plant_params):
        fn.cache_clear()


def _alone(base: Scenario, row: dict[str, object]) -> scarapid.ScenarioResult | str:
    """The run of one variation through the general path (``with_``, ``run``), or its error as run_batch words it."""
    _forget()
    try:
        sc = base.with_(row)
    except ParameterError:
        raise
    except scarapid.ScarapidError as exc:
        return f"{type(exc).__name__}: {exc}"
    return sc.run()


def _same(batch: scarapid.BatchScenarioResult, base: Scenario, rows: list[dict[str, object]]) -> None:
    alone = [_alone(base, r) for r in rows]
    _forget()
    for i, (one, row) in enumerate(zip(alone, rows)):
        if isinstance(one, str):
            assert batch.status[i] == NOT_BUILT and batch.failures[i] == one, row
            continue
        got = batch[i]
        assert got.metrics == one.metrics, row
        assert got.stats == one.stats, row
        np.testing.assert_array_equal(got.x, one.x, err_msg=str(row))
        for k in ("tau", "q", "q_ref", "tip", "payload", "disturbance"):
            np.testing.assert_array_equal(getattr(got, k), getattr(one, k), err_msg=f"{row}: {k}")
        a, b = batch.scenarios[i], one.scenario
        assert a == b and a.to_mapping() == b.to_mapping(), row
        pa, pb = a.plan, b.plan
        for k in ("p", "x0", "timepts", "breaks", "u"):
            np.testing.assert_array_equal(getattr(pa, k), getattr(pb, k), err_msg=f"{row}: plan.{k}")
        assert pa.group_key() == (pb.rhs, pb.timepts.tobytes(), pb.breaks.tobytes(), pb.options)


def test_every_kind_of_numeric_override_equals_its_own_run_bitwise():
    base = scarapid.load_scenario("zhang")
    rows: list[dict[str, object]] = [
        {},
        {"payload.mass_kg": 0.5},
        {"payload.mass_kg": 4.25, "payload.inertia_kg_m2": 0.01},
        {"controller.KP[0]": 12.0},
        {"controller.KP": [8.0, 3.0], "controller.KD[1]": 0.09},
        {"reference.t_f_s": 1.25, "simulation.t_end": 1.25, "requirement.J_samples": 1250},
        {"reference.t_b_s": 0.25},
        {"initial.error_rad": [1e-3, -2e-3]},
        {"initial.q_rad": [0.3, 1.1]},  # (a start off the path: a large transient)
        {"simulation.t_end": 1.5},
        {"reference.t_f_s": 1e-9},  # no admissible blend: a failed build between successes
        {"payload.mass_kg": 1.0, "controller.J_eff_payload_kg": 1.0},  # the motor solved again
        {"controller": {"KI": [60.0, 30.0]}},  # a section's table
    ]
    batch = scarapid.run_batch(base, rows, n_threads=2)
    assert list(batch.status != 0) == [False] * 10 + [True] + [False] * 2
    _same(batch, base, rows)


@pytest.mark.parametrize("small", [False, True], ids=["one block", "blocks of 3, memos of 4"])
def test_pole_placement_designs_in_bulk_as_one_at_a_time(monkeypatch, small):
    if small:  # variations built in several blocks, the memos of the designs emptied between them
        monkeypatch.setattr(core, "_BLOCK", 3)
        monkeypatch.setattr(core, "_INERTIA_MAX", 4)
        monkeypatch.setattr(ctl, "_PLACED_MAX", 4)
    base = scarapid.load_scenario("zhang", {**PID_DESIGN, "arm.C1": 0.5, "arm.C2": 0.5})  # B_eff = C_k
    rows: list[dict[str, object]] = [{"payload.mass_kg": m} for m in np.linspace(0.0, 6.0, 7)]
    rows += [{"controller.p_per_s[0]": 40.0}, {"controller.zeta": [0.7, 0.8], "payload.mass_kg": 3.0},
             {"controller.omega_n_rad_s": [0.1, 0.1], "controller.p_per_s": [0.01, 0.01]},  # K_D <= 0: not built
             {"controller.design_payload_kg": 2.0, "payload.mass_kg": 5.0}]
    _forget()
    batch = scarapid.run_batch(base, rows)
    assert batch.status[9] == NOT_BUILT and "K_D" in batch.failures[9]
    _same(batch, base, rows)
    # the gains were re-designed at every payload, and each run's gains are in the result, with units
    gains = batch.controller_params
    k22 = gains["K22"]["values"]
    assert gains["K22"]["unit"] == declarations("zhang")["K22"]["unit"]
    assert len(set(k22[:7])) == 7 and k22[9] is None
    for i in (0, 3, 10):
        sc = batch.scenarios[i]
        assert {n: gains[n]["values"][i] for n in sc.controller.params(sc)} == sc.controller.params(sc)


def test_digital_loop_sensor_seed_and_sample_time_equal_their_own_runs():
    base = scarapid.load_scenario(EXAMPLES / "digital_pid_on_zhang_move.toml")
    rows: list[dict[str, object]] = [{"sensor.seed": s} for s in (1, 2, 3)]
    rows += [{"controller.sample_time_s": 0.0005}, {"payload.mass_kg": 3.0, "sensor.noise_std_rad": 3e-5},
             {"controller.sample_time_s": 0.0003}]  # not a whole number of dt: refused
    with pytest.raises(ParameterError, match="sample_time_s"):
        scarapid.run_batch(base, rows)
    rows = rows[:-1]
    batch = scarapid.run_batch(base, rows)
    assert batch.ok.all()
    assert batch[0].metrics != batch[1].metrics  # another seed, other noise
    _same(batch, base, rows)


def test_structures_group_by_kernel_and_numeric_rows_build_without_with_(monkeypatch):
    base = scarapid.load_scenario("ngamsom-case2", {"simulation.t_end": 2.0})
    calls: list[object] = []
    real = Scenario.with_
    monkeypatch.setattr(Scenario, "with_", lambda self, *a, **k: calls.append(a) or real(self, *a, **k))
    numeric = [{"payload.mean_kg": m} for m in (1.1, 1.5, 2.0)] + [{"disturbance.initial_sign": [-1, 1]}]
    batched = []
    real_sim = core.simulate_batch
    monkeypatch.setattr(core, "simulate_batch", lambda *a, **k: batched.append(a[0]) or real_sim(*a, **k))
    scarapid.run_batch(base, numeric)
    assert calls == [] and len(batched) == 1  # built as data, one compiled batch
    rows = [*numeric, {"controller.kind": "smc"}, {"reference.kind": "hold", "reference.q_rad": [0.2, 0.4]},
            {"controller.kind": "smc", "controller.gain_rad_s2": [40.0, 90.0]}]
    batched.clear()
    batch = scarapid.run_batch(base, rows)
    assert len(calls) == 3  # the kinds go through with_
    # one compiled batch per kernel and grid: the held pose runs on the sinusoid's kernel, with the PID rows
    assert sorted(batched) == ["ngamsom_sinusoid_pid_rhs", "ngamsom_sinusoid_smc_rhs"]
    monkeypatch.setattr(Scenario, "with_", real)
    monkeypatch.setattr(core, "simulate_batch", real_sim)
    _same(batch, base, rows)


def test_a_refused_value_raises_as_with_does_and_changes_nothing():
    base = scarapid.load_scenario("zhang")
    before = base.to_mapping()
    for row, match in (({"payload.mass_kg": -1.0}, r"\[payload\] mass_kg must be >= 0"),
                       ({"controller.KP[5]": 1.0}, "index 5 is out of range"),
                       ({"payload.mas_kg": 1.0}, "unknown key 'mas_kg'"),
                       ({"controller.KP": [1.0, float("nan")]}, "must be finite")):
        with pytest.raises(ParameterError, match=match) as got:
            scarapid.run_batch(base, [{"payload.mass_kg": 1.0}, row])
        with pytest.raises(ParameterError) as want:
            base.with_(row)
        assert str(got.value) == str(want.value)
    assert base.to_mapping() == before


def test_shared_plan_pieces_are_read_only():
    base = scarapid.load_scenario("zhang")
    batch = scarapid.run_batch(base, {"payload.mass_kg": [1.0, 2.0]})
    a, b = (sc.plan for sc in batch.scenarios)
    assert a.timepts is b.timepts and a.u is b.u  # resolved once for both
    for arr in (a.timepts, a.breaks, a.u, a.x0):
        with pytest.raises(ValueError, match="read-only"):
            arr[0] = 1.0


def test_a_sweep_writes_the_gains_each_run_used_as_columns_with_units():
    import json

    from scarapid._build import DIGEST
    from scarapid.sweeps import read_spec
    from scarapid.sweeps.layout import layout, schema_of
    from scarapid.sweeps.runner import _probe, run_chunk

    spec = read_spec({"scenario": "zhang-pole-design.toml",
                      "axis": [{"key": "controller.p_per_s[0]", "values": [20.0, 30.0, 40.0]}]},
                     base_dir=EXAMPLES / "sweeps")
    columns = layout(spec, _probe(spec))
    names = [c["name"] for c in columns["controller"]]
    assert names[:2] == ["controller.J_m", "controller.r"] and "controller.KP1" in names
    unit = {c["name"]: c["unit"] for c in columns["controller"]}
    assert unit["controller.KP1"] == "N*m/rad" and unit["controller.KI1"] == "N*m/(rad*s)"
    assert not set(names) & {c["name"] for c in columns["metrics"] + columns["coordinates"]}
    assert schema_of(columns).field("controller.KD1").metadata == {b"unit": b"N*m*s/rad"}
    rows = spec.rows(0, spec.n_runs)
    table, _ = run_chunk(json.dumps(spec.base.to_mapping(), sort_keys=True), 0, rows, columns, 1, DIGEST)
    kp1 = table.column("controller.KP1").to_pylist()
    want = scarapid.run_batch(spec.base, rows).controller_params
    for n in names:
        assert table.column(n).to_pylist() == want[n.split(".", 1)[1]]["values"], n
    assert kp1[0] < kp1[1] < kp1[2]  # K_P = (omega_n^2 + 2 zeta omega_n p) J_eff grows with p
    # the coupling key is a parameter of its own name: an axis over it is its column
    over = read_spec({"scenario": "zhang-pole-design.toml",
                      "axis": [{"key": "controller.coupling", "values": [0.5, 1.0]}]}, base_dir=EXAMPLES / "sweeps")
    cols = layout(over, _probe(over))
    assert "controller.coupling" not in [c["name"] for c in cols["controller"]]
    assert "controller.coupling" in [c["name"] for c in cols["coordinates"]]
