"""The sampling study: its sweeps against direct runs, its thresholds re-checked, its command and bad input."""

from __future__ import annotations

import json

import numpy as np
import pytest

import scarapid
from scarapid import cli
from scarapid.errors import ParameterError
from scarapid.studies import sampling_study
from scarapid.studies.sampling import ACCURATE


@pytest.fixture(scope="module")
def zhang():
    return scarapid.load_scenario("zhang")


@pytest.fixture(scope="module")
def study(zhang):
    # delay 1: |e(t_f)| <= 2.5 mm stops holding between 11.3 and 16 ms (a loop near its stability limit)
    return sampling_study(zhang, sample_times_s=[2e-3, 4e-3, 8e-3, 11.3e-3, 16e-3], delays=(0, 1),
                          torque_fractions=(1.0, 0.8), torque_sample_time_s=1e-3,
                          back_calculation_gain=15.0)


def test_every_row_is_the_direct_run_of_that_scenario(zhang, study):
    base = zhang.with_(ACCURATE)
    assert study.continuous == base.run().metrics
    direct = base.with_({"controller.sample_time_s": 4e-3, "controller.delay_samples": 1}).run()
    assert study.by_sample_time[1][1] == direct.metrics
    cont = base.run()
    assert study.deviation_rad[1][1] == np.max(np.abs(direct.q - cont.q))
    lim = study.torque_limits_Nm[1]
    peak = base.with_({"controller.sample_time_s": 1e-3}).run().metrics["max_abs_tau_Nm"]
    np.testing.assert_array_equal(lim, 0.8 * np.array(peak))
    clamp = base.with_({"controller.sample_time_s": 1e-3, "actuator.torque_limit_Nm": lim.tolist(),
                        "actuator.anti_windup": "clamp", "actuator.back_calculation_gain": 15.0}).run()
    assert study.by_torque_limit["clamp"][1] == clamp.metrics


def test_deviation_converges_at_first_order(study):
    d = study.deviation_rad[0]
    assert np.all(np.diff(d) > 0)
    assert 0.8 <= study.observed_order(0) <= 1.3
    assert 0.8 <= study.observed_order(0, points=4) <= 1.3


def test_threshold_brackets_hold_on_rerun(zhang, study):
    th = study.thresholds[("e_tf", 1)]
    assert th["grid_holds_up_to_s"] == pytest.approx(11.3e-3) and th["grid_fails_from_s"] == pytest.approx(16e-3)
    lo, hi = th["holds_up_to_s"], th["fails_from_s"]
    assert 11.3e-3 <= lo < hi <= 16e-3 and hi / lo == pytest.approx((16 / 11.3) ** (1 / 64), rel=1e-9)
    base = zhang.with_(ACCURATE)
    runs = [base.with_({"controller.sample_time_s": t, "controller.delay_samples": 1}).run().metrics for t in (lo, hi)]
    assert runs[0]["e_tf_mm"] <= 2.5 < runs[1]["e_tf_mm"]
    assert study.thresholds[("e_tf", 0)]["fails_from_s"] is None  # no delay: holds on the whole sweep
    # J fails in continuous time already: said so, not a threshold
    assert "J <= 2.5 mm^2: fails already in continuous time" in study.threshold_lines()


def test_anti_windup_recovers_the_saturated_move(study):
    none, clamp, back = (study.by_torque_limit[a][1] for a in ("none", "clamp", "back_calculation"))
    assert max(none["saturated_fraction"]) > 0.5
    assert clamp["e_tf_mm"] < 0.2 * none["e_tf_mm"] and back["e_tf_mm"] < 0.2 * none["e_tf_mm"]
    assert study.by_torque_limit["none"][0]["e_tf_mm"] <= 2.5  # at the peak itself nothing saturates for long


def test_markdown_tables_are_well_formed(study):
    for table in (study.sample_time_markdown(), study.torque_limit_markdown()):
        rows = [r for r in table.splitlines() if r.startswith("|")]
        widths = {r.replace("\\|", "").count("|") for r in rows}
        assert len(widths) == 1, table


def test_run_batch_judges_each_run_by_its_own_limit_and_move(zhang):
    """Runs of one compiled batch may differ in torque limit and move duration (a regression)."""
    var = [{"actuator.torque_limit_Nm": [2.5, 1.6]}, {"actuator.torque_limit_Nm": [2.0, 1.2]},
           {"reference.t_f_s": 0.9, "reference.t_b_s": 0.3, "requirement.J_samples": 900}, {}]
    batch = scarapid.run_batch(zhang, var, n_threads=2)
    for v, r in zip(var, batch.results):
        assert r.metrics == zhang.with_(v).run().metrics


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [({"sample_times_s": [2e-3, 1e-3]}, "increase"), ({"sample_times_s": [0.0, 1e-3]}, "positive"),
     ({"sample_times_s": []}, "non-empty"), ({"torque_fractions": [1.2]}, "exceed"),
     ({"torque_fractions": [np.nan]}, "positive"), ({"delays": [2]}, "delays"),
     ({"anti_windup": ["windup"]}, "anti_windup"),
     ({"back_calculation_gain": -1.0}, "back_calculation_gain"), ({"sample_times_s": [2.0]}, "horizon")],
)
def test_bad_input_is_a_parameter_error(zhang, kwargs, match):
    with pytest.raises(ParameterError, match=match):
        sampling_study(zhang, **{"torque_fractions": (1.0,), "refine": False, **kwargs})


def test_command_line(tmp_path, capsys):
    out = tmp_path / "st"
    argv = ["study", "sampling", "--preset", "zhang", "--sample-times-ms", "1", "2", "--delays", "0",
            "--torque-fractions", "1", "0.8", "--anti-windup", "none", "clamp", "--torque-sample-time-ms", "1",
            "--no-refine", "--out", str(out), "--json"]
    assert cli.main(argv) == 0
    data = json.loads(capsys.readouterr().out)
    assert data["sample_time"]["sample_times_s"] == [1e-3, 2e-3]
    assert set(data["torque_limit"]["runs"]) == {"none", "clamp"} and data["torque_limit"]["sample_time_s"] == 1e-3
    assert sorted(p.name for p in out.iterdir()) == ["zhang_sample_time.png", "zhang_sampling.json",
                                                     "zhang_torque_limit.png"]
    assert json.loads((out / "zhang_sampling.json").read_text()) == data
    assert cli.main(["study", "sampling", "--preset", "zhang", "--torque-fractions", "2"]) == 2
    assert "must not exceed 1" in capsys.readouterr().err


def test_run_batch_flags_a_variation_without_a_design_and_raises_on_a_malformed_one(zhang):
    """Pole placement with K_D < 0 has no solution: that run fails, the others run (as the sweeps need)."""
    from scarapid.scenario.core import NOT_BUILT

    design = {"controller.design": "pole_placement", "controller.KP": None, "controller.KI": None,
              "controller.KD": None, "controller.p_per_s": [40.0, 40.0], "controller.zeta": [1.0, 1.0]}
    good = zhang.with_({**design, "controller.omega_n_rad_s": [40.0, 40.0]})
    with pytest.raises(scarapid.errors.DesignError) as exc:
        good.with_({"controller.p_per_s": [1.0, 1.0], "controller.omega_n_rad_s": [1.0, 1.0]})
    batch = scarapid.run_batch(good, [{}, {"controller.p_per_s": [1.0, 1.0], "controller.omega_n_rad_s": [1.0, 1.0]}])
    assert list(batch.status) == [0, NOT_BUILT] and batch.scenarios[1] is None
    assert batch.failures == {1: f"DesignError: {exc.value}"}
    assert batch.results[0].metrics == good.run().metrics and batch.results[1].metrics["requirement_met"] is False
    assert "failed" in repr(batch.results[1]) and batch.to_dict()["status"] == [0, NOT_BUILT]
    with pytest.raises(ParameterError, match="unknown"):
        scarapid.run_batch(good, [{}, {"controller.omega": 3.0}])


def test_a_digital_scenario_keeps_its_delay_discretisation_filter_encoder_and_noise():
    """The shipped digital example (delay, Tustin, filter, encoder, noise, clamp): each row is the direct run."""
    sc = scarapid.load_scenario("examples/digital_pid_on_zhang_move.toml")
    st = sampling_study(sc, sample_times_s=[1e-3, 2e-3], torque_fractions=(1.0,), anti_windup=("clamp",),
                        refine=False)
    base = sc.with_(ACCURATE)
    cont = base.with_({"controller.sample_time_s": None, "controller.delay_samples": 0,
                       "controller.discretization": "backward_euler", "controller.derivative_filter_s": 0.0,
                       "sensor.encoder_counts_per_rev": None, "sensor.noise_std_rad": 0.0}).run()
    assert st.continuous == cont.metrics
    for d in (0, 1):
        direct = base.with_({"controller.sample_time_s": 2e-3, "controller.delay_samples": d}).run()
        assert direct.scenario.controller.discretization == "tustin" and direct.scenario.sensor.noise_std_rad
        assert st.by_sample_time[d][1] == direct.metrics
        assert st.deviation_rad[d][1] == np.max(np.abs(direct.q - cont.q))
    text = st.sample_time_markdown()
    assert ("- every sample time keeps the scenario's [controller] discretization = 'tustin', [controller] "
            "derivative_filter_s = 0.002, [sensor] encoder_counts_per_rev = [65536, 65536], [sensor] "
            "noise_std_rad = 1e-05; the continuous reference leaves them out") in text
    assert set(st.to_dict()) == {"scenario", "continuous", "sample_time", "thresholds", "torque_limit", "n_runs"}
