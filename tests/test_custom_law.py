"""Your own control law (scarapid.controllers.custom): traced in CasADi, compiled on demand, checked.

A built-in law written again as a custom law must run the same trajectories (computed torque, continuous
and digital: the same mathematics through another expression graph, so rounding only); its numbers are
parameters (two gains, one trace, one build); a PD plus gravity law in a few lines holds a pose under
gravity where the same PD alone sags; every bad law is refused by name before anything is built.
"""

from __future__ import annotations

import os
from pathlib import Path

import numpy as np
import pytest

import scarapid
from scarapid.errors import ParameterError

pytestmark = [pytest.mark.slow, pytest.mark.codegen]

ca = pytest.importorskip("casadi")


def ctc_law(s):
    kp, kd, ki = s.params["kp"], s.params["kd"], s.params["ki"]
    e, ed = s.q_ref - s.q, s.qd_ref - s.qd
    return s.M(s.q) @ (s.qdd_ref + kd * ed + kp * e + ki * s.xi) + s.h(s.q, s.qd)


def pd_gravity(s):
    kp, kd = s.params["kp"], s.params["kd"]
    return kp * (s.q_ref - s.q) + kd * (s.qd_ref - s.qd) + s.g(s.q)


@pytest.fixture(scope="module", autouse=True)
def laws():
    scarapid.controllers.custom("my_ctc", ctc_law, params={"kp": 4800.0, "kd": 120.0, "ki": 64000.0})
    scarapid.controllers.custom("pd_gravity", pd_gravity, params={"kp": 400.0, "kd": 40.0})


@pytest.mark.parametrize("digital", [False, True], ids=["continuous", "digital"])
def test_computed_torque_written_as_a_custom_law_runs_the_same_trajectory(digital):
    changes = {"simulation.t_end": 2.0, "controller.kind": "ctc"}
    if digital:
        changes["controller.sample_time_s"] = 0.001
    builtin = scarapid.load_scenario("ngamsom-case1", changes)
    table = {"kind": "custom", "law": "my_ctc", **({"sample_time_s": 0.001} if digital else {})}
    mine = builtin.with_(controller=table)
    assert mine.controller.generated_controller(mine).startswith("custom_")
    a, b = builtin.run(), mine.run()
    # measured 2.4e-15 rad (continuous) with |q| up to 1.6 rad: the same law, another expression graph
    assert np.max(np.abs(a.q - b.q)) < 1e-12
    assert np.max(np.abs(a.tau - b.tau)) < 1e-9 * np.max(np.abs(a.tau))


def test_numbers_are_parameters_one_trace_many_gains():
    base = scarapid.load_scenario("ngamsom-case1", {"simulation.t_end": 1.0})
    soft = base.with_(controller={"kind": "custom", "law": "my_ctc", "parameters": {"kp": 400.0, "kd": 40.0}})
    stiff = base.with_(controller={"kind": "custom", "law": "my_ctc"})
    assert soft.controller.generated_controller(soft) == stiff.controller.generated_controller(stiff)
    batch = scarapid.run_batch(stiff, [{"controller.parameters": {"kp": 400.0, "kd": 40.0}}, {}])
    e_soft, e_stiff = (np.max(np.abs(batch[i].e)) for i in (0, 1))
    assert np.max(np.abs(batch[0].q - soft.run().q)) == 0.0
    assert e_soft > e_stiff  # the softer outer loop tracks worse


def test_pd_plus_gravity_holds_a_pose_the_plain_pd_lets_sag():
    doc = {"arm": {"model": "zhang", "convention": "paper"},  # in-plane gravity 9.81 m/s^2
           "reference": {"kind": "hold", "q_rad": [0.3, 0.9]},
           "controller": {"kind": "custom", "law": "pd_gravity", "estimate": "exact"},
           "initial": {"q_rad": [0.3, 0.9]},
           "simulation": {"method": "rk4", "dt": 0.001, "t_end": 1.0, "output_dt": 0.01}}
    held = scarapid.load_scenario(doc).run()
    assert np.max(np.abs(held.e)) < 1e-12  # gravity cancelled exactly, the pose is an equilibrium at zero error
    pd = scarapid.load_scenario({**doc, "controller": {"kind": "pid", "KP": [400.0, 400.0], "KI": [0.0, 0.0],
                                                       "KD": [40.0, 40.0]}}).run()
    assert np.max(np.abs(pd.e)) > 1e-3


def _case1(**sections):
    return scarapid.load_scenario("ngamsom-case1", {"simulation.t_end": 1.0}).with_(**sections)


def _cache_entries() -> set[str]:
    root = Path(os.environ["SCARAPID_CACHE"])
    return {p.name for p in root.iterdir()} if root.exists() else set()


@pytest.mark.parametrize(("law", "words"), [
    (lambda s: s.q[0], r"returned shape \(1, 1\); the torque of 2 joints is \(2,\)"),
    (lambda s: s.q * ca.SX.sym("k_secret"), r"uses the symbol\(s\) k_secret it was not given"),
    (lambda s: 1 / 0, r"raised ZeroDivisionError"),
    (lambda s: s.xi**2, r"affine in the integral state xi"),
    (lambda s: s.M(s.h(s.q, s.qd)) @ s.q, r"calls M\(\.\.\.\) on another model call's result"),
    (lambda s: "torque", r"must return the torque as a CasADi expression"),
])
def test_bad_laws_are_refused_before_anything_is_built(law, words):
    scarapid.controllers.custom("bad", law)
    before = _cache_entries()
    with pytest.raises(ParameterError, match=words):
        _case1(controller={"kind": "custom", "law": "bad"})
    assert _cache_entries() == before


@pytest.mark.parametrize(("call", "words"), [
    (lambda: scarapid.controllers.custom("not a name", ctc_law), "identifier"),
    (lambda: scarapid.controllers.custom("x", 3.0), "callable"),
    (lambda: scarapid.controllers.custom("x", ctc_law, params={"kp": float("nan")}), "finite number"),
    (lambda: _case1(controller={"kind": "custom", "law": "nobody"}), "no custom law 'nobody' is registered"),
    (lambda: _case1(controller={"kind": "custom"}), 'needs law = "<name>"'),
    (lambda: _case1(controller={"kind": "custom", "law": "my_ctc", "parameters": {"kq": 1.0}}),
     "has no parameter 'kq'"),
])
def test_bad_registrations_and_sections(call, words):
    with pytest.raises(ParameterError, match=words):
        call()
