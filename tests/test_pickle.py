"""Arms, scenarios and their results pickle, so that users can hand them to Dask or multiprocessing workers.

Each object goes through ``pickle`` and, where it is installed, ``cloudpickle`` (what Dask uses for
closures). A round-tripped arm gives bitwise the same mechanics, a round-tripped scenario runs to
bitwise the same states and signals, and results compare equal array by array. A scenario pickles as
its configuration, not its resolved plan (grids, parameter vector), so its pickle does not grow with
the output grid. Last, a ``spawn`` process pool (nothing inherited from this process) runs a scenario
and an arm's method in a worker and returns the same bits.
"""

from __future__ import annotations

import concurrent.futures
import multiprocessing
import pickle
from pathlib import Path

import numpy as np
import pytest

import scarapid
from scarapid.scenario.results import BatchScenarioResult, ScenarioResult

EXAMPLES = sorted((Path(__file__).parents[1] / "examples").glob("*.toml"))


def picklers():
    out = [pytest.param(pickle, id="pickle")]
    try:
        import cloudpickle
    except ImportError:  # pragma: no cover - cloudpickle comes with Dask (the sweeps extra)
        return out
    return [*out, pytest.param(cloudpickle, id="cloudpickle")]


def round_trip(mod, obj):
    return pickle.loads(mod.dumps(obj))  # cloudpickle writes standard pickles: pickle reads them


def same_bits(a, b) -> bool:
    """Equal arrays of one dtype and shape, bit for bit (NaN where NaN, -0.0 where -0.0)."""
    a, b = np.asarray(a), np.asarray(b)
    return a.dtype == b.dtype and a.shape == b.shape and a.tobytes() == b.tobytes()


def assert_same_result(a: ScenarioResult, b: ScenarioResult) -> None:
    assert type(b) is ScenarioResult and b.rhs == a.rhs and b.digest == a.digest
    assert b.state_names == a.state_names and b.stats == a.stats
    np.testing.assert_equal(b.metrics, a.metrics)  # nested dicts and lists; NaN equals NaN
    assert same_bits(b.t, a.t) and (a.x is None) == (b.x is None) and (a.x is None or same_bits(b.x, a.x))
    assert sorted(b.signals) == sorted(a.signals)
    for k, v in a.signals.items():
        assert (v is None and b.signals[k] is None) or same_bits(b.signals[k], v), k


@pytest.mark.parametrize("mod", picklers())
@pytest.mark.parametrize(("name", "params"), [("zhang", {}), ("ngamsom", {"m_p": 1.5}),
                                              ("zhang", {"m1": 9.0, "Lc1": 0.1, "g_plane": 9.81})])
def test_an_arm_round_trips_to_the_same_mechanics(mod, name, params):
    arm = scarapid.model(name, **params)
    blob = mod.dumps(arm)
    back = pickle.loads(blob)
    assert len(blob) < 1024  # the constructor's arguments, not arrays
    assert dict(back.params) == dict(arm.params) and dict(back.given) == dict(arm.given)
    assert back.convention == arm.convention and repr(back) == repr(arm) and same_bits(back.p, arm.p)
    q = np.random.default_rng(5).uniform(-3, 3, (50, 2))
    qd = np.random.default_rng(6).uniform(-2, 2, (50, 2))
    assert same_bits(back.mass_matrix(q), arm.mass_matrix(q))
    assert same_bits(back.forward_dynamics(q, qd, qd), arm.forward_dynamics(q, qd, qd))
    assert dict(back.with_params(m2=4.0).params) == dict(arm.with_params(m2=4.0).params)  # derived defaults follow


@pytest.mark.parametrize("mod", picklers())
@pytest.mark.parametrize("source", ["zhang", "ngamsom-case1", "ngamsom-case2", *EXAMPLES],
                         ids=lambda s: getattr(s, "stem", s))
def test_a_scenario_round_trips_and_runs_to_the_same_bits(mod, source):
    sc = scarapid.load_scenario(source)
    back = round_trip(mod, sc)
    assert type(back) is scarapid.Scenario and back.to_mapping() == sc.to_mapping() and back.name == sc.name
    assert back == sc  # the components compare equal field by field
    assert_same_result(sc.run(), back.run())


def test_a_scenario_pickles_as_its_configuration_not_its_plan():
    coarse = scarapid.load_scenario("ngamsom-case1")
    fine = coarse.with_(simulation={"output_dt": 1e-5})  # 2e6 output times in its plan
    assert fine.plan.timepts.size == 2_000_001 and "plan" in vars(fine)
    sizes = {len(pickle.dumps(s)) for s in (coarse, fine)}
    assert max(sizes) - min(sizes) < 16 and max(sizes) < 4096, sizes  # (the two differ in one number)
    assert "plan" not in vars(pickle.loads(pickle.dumps(fine)))  # resolved again on first use
    noisy = scarapid.load_scenario("ngamsom-case1", {"controller.sample_time_s": 1e-3, "sensor.noise_std_rad": 1e-4,
                                                     "sensor.seed": 2**64 - 1, "simulation.t_end": 0.2})
    assert_same_result(noisy.run(), pickle.loads(pickle.dumps(noisy)).run())  # the seed crosses whole


@pytest.mark.parametrize("mod", picklers())
def test_results_round_trip_array_by_array(mod):
    sc = scarapid.load_scenario("ngamsom-case1", {"simulation.t_end": 2.0})
    res = sc.run()
    back = round_trip(mod, res)
    assert_same_result(res, back)
    assert back.scenario.to_mapping() == sc.to_mapping() and same_bits(back.e, res.e) and same_bits(back.q, res.q)
    arrays = res.t.nbytes + res.x.nbytes + sum(v.nbytes for v in res.signals.values() if v is not None)
    assert len(pickle.dumps(res)) < arrays + 8192  # the arrays and the scenario's configuration
    batch = scarapid.run_batch(sc, {"payload.mean_kg": [1.2, 1.5, 2.0]})
    again = round_trip(mod, batch)
    assert type(again) is BatchScenarioResult and len(again) == 3
    assert same_bits(again.status, batch.status) and again.failures == batch.failures and again.timing == batch.timing
    for a, b in zip(batch.results, again.results, strict=True):
        assert_same_result(a, b)
    np.testing.assert_equal(again.metrics, batch.metrics)
    assert [s.to_mapping() for s in again.scenarios] == [s.to_mapping() for s in batch.scenarios]


def test_a_spawned_worker_runs_a_scenario_to_the_same_bits():
    sc = scarapid.load_scenario("zhang", {"payload.mass_kg": 2.0})
    arm = scarapid.model("ngamsom", m_p=1.5)
    q = np.array([[0.3, -0.7], [1.1, 0.4]])
    # a fresh interpreter: everything crosses by pickle. An executor, not a Pool: a worker that dies
    # (a task it cannot unpickle) breaks the executor with an error where a Pool waits for ever
    ctx = multiprocessing.get_context("spawn")
    with concurrent.futures.ProcessPoolExecutor(1, mp_context=ctx) as pool:
        remote = pool.submit(scarapid.Scenario.run, sc).result(timeout=120)
        M = pool.submit(scarapid.Arm.mass_matrix, arm, q).result(timeout=120)
    assert_same_result(sc.run(), remote)
    assert same_bits(M, arm.mass_matrix(q))
