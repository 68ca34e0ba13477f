"""Defects found by trying the command line as a user would, each reproduced first.

Ctrl-C and a full disk are one line with their exit codes, ``--set KEY=`` removes a key, a step
budget the compiled core cannot count and ``--rate-tol`` without ``--continuum`` are refused, and
``scarapid run`` shows the gains the run used. Values: seeds have a declared range, a band or J
that cannot be evaluated is reported so rather than failed or demanded, and state names, ``evaluate``
buffers and parameter vectors, controller keywords and jump maps are checked.
"""

from __future__ import annotations

import errno
import json

import pytest

import scarapid
from scarapid import ParameterError
from scarapid.cli import main


def run(capsys, *argv):
    code = main(list(argv))
    out, err = capsys.readouterr()
    return code, out, err


def test_ctrl_c_is_one_line_and_exit_code_130(capsys, monkeypatch):
    def interrupted(self):
        raise KeyboardInterrupt

    monkeypatch.setattr(scarapid.Scenario, "run", interrupted)
    code, out, err = run(capsys, "run", "--preset", "zhang")
    assert code == 130 and err == "scarapid: interrupted\n" and out == ""


def test_a_full_disk_is_one_line_and_exit_code_2(capsys, monkeypatch, tmp_path):
    def full(path):
        raise OSError(errno.ENOSPC, "No space left on device", str(path))

    monkeypatch.setattr("scarapid._io.json_writer", lambda data: full)  # the command imports it when it runs
    code, _, err = run(capsys, "run", "--preset", "zhang", "--out", str(tmp_path / "o"))
    assert code == 2 and err.startswith("scarapid: error: No space left on device (") and len(err.splitlines()) == 1
    assert not (tmp_path / "o").exists()


def test_a_real_full_disk_is_one_line_naming_the_file_and_leaves_nothing(capsys, tmp_path, tmpfs):
    disk = tmpfs(tmp_path / "disk", size="64k", free=8192)  # room for the JSON, not the figure
    for out in (disk / "new", disk / "old"):
        if out.name == "old":
            out.mkdir()
            (out / "zhang.json").write_text("before")
        code, _, err = run(capsys, "run", "--preset", "zhang", "--out", str(out))
        assert code == 2 and err == f"scarapid: error: No space left on device ({out / 'zhang.png'})\n"
    assert sorted(p.name for p in disk.iterdir()) == ["fill", "old"]  # no temporary entry, no half directory
    assert [p.name for p in (disk / "old").iterdir()] == ["zhang.json"] and (disk / "old" / "zhang.json").read_text() \
        == "before"


def test_set_with_an_empty_value_removes_the_key_on_the_command_line(capsys):
    code, out, err = run(capsys, "run", "--preset", "zhang", "--set", "reference.t_b_s=", "--set",
                         "reference.speed_m_s=0.5", "--json")
    assert code == 0, err
    ref = json.loads(out)["scenario"]["reference"]
    assert "t_b_s" not in ref and ref["speed_m_s"] == 0.5


def test_a_step_budget_beyond_64_bits_is_a_parameter_error():
    assert scarapid.SimOptions(max_steps=2**63 - 1).max_steps == 2**63 - 1
    with pytest.raises(ParameterError, match="max_steps must be <= 9223372036854775807"):
        scarapid.SimOptions(max_steps=2**63)
    with pytest.raises(ParameterError, match="max_steps must be <= 9223372036854775807, got 18446744073709551616"):
        scarapid.load_scenario("zhang", {"simulation.max_steps": 2**64})


def test_rate_tol_without_continuum_is_refused(capsys):
    code, _, err = run(capsys, "ngamsom", "certify", "--rate-tol", "1e-4")
    assert code == 2 and "--rate-tol is the continuum certificate's tolerance: it needs --continuum" in err


def test_run_shows_the_gains_it_used(capsys, tmp_path):
    code, out, _ = run(capsys, "run", "--preset", "ngamsom-case1", "--out", str(tmp_path))
    used = json.loads((tmp_path / "ngamsom-case1.json").read_text())["controller"]
    assert used["kind"] == "pid" and used["params"]["K11"]["unit"] == "N*m/rad (per state unit)"
    K = scarapid.load_scenario("ngamsom-case1").controller.gain(scarapid.load_scenario("ngamsom-case1"))
    assert used["params"]["K11"]["value"] == K[0, 0] and used["params"]["K26"]["value"] == K[1, 5]
    code, out, _ = run(capsys, "run", "--preset", "zhang")
    line = [ln for ln in out.splitlines() if ln.startswith("  controller (drive_pid): ")]
    assert len(line) == 1 and "KP1 = 9.003 N*m/rad" in line[0] and "r = 0.0698869," in line[0]


def test_the_readme_anti_windup_figure_comes_from_the_command_beside_it(capsys):
    """README: "2.29 mm with back-calculation" under a command that gave 16.75 mm (the gain was the report's)."""
    import re
    import shlex
    from pathlib import Path

    readme = (Path(__file__).parents[1] / "README.md").read_text()
    command = re.search(r"^scarapid (study sampling --preset zhang .*) --out out/$", readme, re.M)
    assert command is not None and "--back-calculation-gain tracking" in command.group(1)
    printed = re.search(r"Zhang at 0\.8 of the peak motor torque: .* ([0-9.]+) mm with back-calculation", readme)
    assert printed is not None

    def at_08(*extra):
        code, out, _ = run(capsys, *shlex.split(command.group(1)), "--no-refine", "--json", *extra)
        tl = json.loads(out)["torque_limit"]
        assert code == 0 and tl["fractions"][1] == 0.8
        return tl["runs"]["back_calculation"][1]["e_tf_mm"], tl["back_calculation_gain_per_s"]

    e_mm, gain = at_08()
    assert round(e_mm, 2) == float(printed.group(1)) and gain == pytest.approx(15.547, abs=5e-4)
    # the scenario's own gain (1/s), the study's default, gives the figure the user found
    e_mm, gain = at_08("--back-calculation-gain", "1")
    assert gain == 1.0 and e_mm == pytest.approx(16.75, abs=5e-3)
    code, _, err = run(capsys, "study", "sampling", "--preset", "zhang", "--back-calculation-gain", "fast")
    assert code == 2 and "a number of 1/s or 'tracking', got 'fast'" in err


# ---- values: every entry point checks what it is given (issue 22, item 5) -----------------------------
DIGITAL_NOISE = {"controller.sample_time_s": 1e-3, "sensor.noise_std_rad": 1e-4}


@pytest.mark.parametrize(("seed", "match"), [
    (2**64,
     r"\[sensor\] seed must be < 2\*\*64 \(a seed is an integer with 0 <= seed < 2\*\*64\), got 18446744073709551616"),
    (2**200, r"\[sensor\] seed must be < 2\*\*64 .*, got 16069380442589902755419620923411626025222029937827928353013"),
    (-1, r"\[sensor\] seed must be >= 0 \(a seed is an integer with 0 <= seed < 2\*\*64\), got -1"),
    (1.5, r"\[sensor\] seed must be an integer, got 1.5"),
])
def test_the_sensor_seed_has_a_declared_range(seed, match):
    with pytest.raises(ParameterError, match=match):  # 2**200 used to escape as a ValueError from numpy
        scarapid.load_scenario("ngamsom-case1", {**DIGITAL_NOISE, "sensor.seed": seed})
    from scarapid import _validate as V

    with pytest.raises(ParameterError) as api:  # the tuner's and the certificate's check: the one wording
        V.seed(seed)
    assert f"[sensor] {api.value}" == str(pytest.raises(ParameterError, scarapid.load_scenario, "ngamsom-case1",
                                                          {**DIGITAL_NOISE, "sensor.seed": seed}).value)
    top = scarapid.load_scenario("ngamsom-case1", {**DIGITAL_NOISE, "sensor.seed": 2**64 - 1})
    assert top.sensor.seed == 2**64 - 1 and top.sensor.noise(3).shape == (3, 2)


def test_the_tuner_seed_range_is_checked_before_scipy(capsys, monkeypatch):
    from scarapid.zhang import tune as TU

    def no_scipy(*a, **k):
        raise AssertionError("SciPy was called")

    monkeypatch.setattr(TU, "differential_evolution", no_scipy)
    sc = scarapid.load_scenario("zhang")
    for seed, match in ((2**32, r"^seed must be < 2\*\*32 \(a seed is an integer with 0 <= seed < 2\*\*32\), "
                                r"got 4294967296$"),
                        (-3, r"^seed must be >= 0 \(a seed is an integer with 0 <= seed < 2\*\*32\), got -3$"),
                        ("7", r"^seed must be an integer, got '7'$"),  # (the wording of the loader's)
                        (True, r"^seed must be an integer, got True$")):
        with pytest.raises(ParameterError, match=match):
            TU.tune(sc, None, seed=seed)  # (refused before the bounds are read)
    code, _, err = run(capsys, "zhang", "tune", "--set", "tuner.seed=4294967296")
    assert code == 2
    assert "config [tuner] seed must be < 2**32 (a seed is an integer with 0 <= seed < 2**32), got 4294967296" in err


def test_a_band_after_the_end_is_not_evaluated_rather_than_failed():
    short = scarapid.load_scenario("ngamsom-case1", {"simulation.t_end": 4.0}).run().metrics
    # the band (|e| <= 0.02 rad after 6 s) cannot be judged on a 4 s run: it used to read as failed
    assert short["requirement"] == {"band": None} and short["requirement_met"] is None
    assert short["not_evaluated"] == {"band": "no output time after [requirement] band_after_s = 6 s: the run ends "
                                               "at [simulation] t_end = 4 s"}
    assert short["max_abs_e_after_rad"] is None and short["t_enter_band_s"] is None
    full = scarapid.load_scenario("ngamsom-case1").run().metrics  # the preset's verdict is unchanged
    assert full["requirement"] == {"band": False} and full["requirement_met"] is False and "not_evaluated" not in full
    with_torque = scarapid.load_scenario("ngamsom-case1", {"simulation.t_end": 4.0, "requirement.torque_max_Nm": 1.0})
    m = with_torque.run().metrics
    assert m["requirement"] == {"band": None, "torque": False} and m["requirement_met"] is False  # a failure counts
    from scarapid.studies.sampling import sampling_study

    with pytest.raises(ParameterError, match=r"^the band requirement cannot be judged: no output time after "
                                             r"\[requirement\] band_after_s = 6 s: the run ends at "
                                             r"\[simulation\] t_end = 4 s$"):
        sampling_study(scarapid.load_scenario("ngamsom-case1", {"simulation.t_end": 4.0}))


def test_state_and_input_names_of_the_wrong_length_are_refused():
    arm = scarapid.model("ngamsom")
    t, x0 = [0.0, 0.1], [0.1, 0.2, 0.0, 0.0]
    for names, match in ((["a", "b"], r"state_names must be a list of 4 strings \(one per state\), got \['a', 'b'\]"),
                         (["a", "b", "c", "d", "e"], r"state_names must be a list of 4 strings"),
                         ("abcd", r"state_names must be a list of 4 strings, got the string 'abcd'"),
                         (["a", "a", "b", "c"], r"state_names must be distinct"),
                         ([1, 2, 3, 4], r"state_names must be a list of 4 strings")):
        with pytest.raises(ParameterError, match=match):
            scarapid.simulate("ngamsom_rhs", t, x0, arm, u=[0, 0], state_names=names)
    with pytest.raises(ParameterError, match=r"input_names must be a list of 2 strings \(one per input\)"):
        scarapid.simulate("ngamsom_rhs", t, x0, arm, u=[0, 0], input_names=["tau"])
    res = scarapid.simulate("ngamsom_rhs", t, x0, arm, u=[0, 0], state_names=["a", "b", "c", "d"])
    pytest.importorskip("pandas")
    assert list(res.to_pandas().columns[:4]) == ["a", "b", "c", "d"]


def test_evaluate_checks_its_buffers_and_a_raw_parameter_vector():
    import numpy as np

    arm = scarapid.model("zhang")
    q, qd = np.array([[0.3, 1.4]]), np.array([[0.5, -0.4]])
    with pytest.raises(ParameterError, match=r"^out\[0\] must be a float64 numpy array, got ndarray float32$"):
        scarapid.evaluate("zhang_bias", q, qd, arm.p, out=[np.empty((1, 2), np.float32)])  # was std::bad_cast
    with pytest.raises(ParameterError, match=r"^out\[0\] must be a float64 numpy array, got list$"):
        scarapid.evaluate("zhang_bias", q, qd, arm.p, out=[[0.0, 0.0]])
    bad = arm.p.copy()
    bad[0, 4] = -1.0  # m1 < 0: simulate refuses it, evaluate used to compute with it
    # the message names the parameter as model() does, then where it is (it began with "params[0]", a name
    # evaluate's argument p does not have)
    with pytest.raises(ParameterError, match=r"^m1 \(mass of link 1\) must be > 0 kg, got -1.0 \(row 0 of p\)$"):
        scarapid.evaluate("zhang_bias", q, qd, bad)
    rows = np.tile(arm.p, (3, 1))
    rows[2, 2] = 9.0  # Lc1 > L1
    with pytest.raises(ParameterError, match=r"^Lc1 = 9.0 m puts the centre of mass outside link 1 "
                                             r"\(0 <= Lc1 <= L1 = 0.3 m\) \(row 2 of p\)$"):
        scarapid.evaluate("zhang_bias", np.tile(q, (3, 1)), np.tile(qd, (3, 1)), rows)
    rows[2, 2], rows[1, 4] = arm.p[0, 2], np.inf  # the compiled core's finiteness check comes first
    with pytest.raises(ParameterError, match="p must be finite"):
        scarapid.evaluate("zhang_bias", np.tile(q, (3, 1)), np.tile(qd, (3, 1)), rows)
    with pytest.raises(ParameterError, match="p must be finite"):
        scarapid.evaluate("zhang_bias", q, qd, arm.p * np.nan)
    with pytest.raises(ParameterError, match=r"input p must have shape \(n, 13\)"):
        scarapid.evaluate("zhang_bias", q, qd, arm.p[:, :3])
    out = [np.empty((1, 2))]
    assert scarapid.evaluate("zhang_bias", q, qd, arm.p, out=out)[0] is out[0]
    assert np.array_equal(out[0], scarapid.evaluate("zhang_bias", q, qd, arm.p)[0])


def test_controller_keywords_of_another_kind_are_refused():
    from scarapid.ngamsom.simulate import scenario

    for kw, match in (({"smc": {"lam1": 12.0}},
                       r"^smc= sets the parameters of controller='smc', got controller='pid'$"),
                      ({"controller": "smc", "ctc": {"kp1": 1.0}},
                       r"^ctc= sets the parameters of controller='ctc', got controller='smc'$"),
                      ({"controller": "ctc", "K": [[0.0] * 6] * 2}, r"^K= is the gain of controller='pid'"),
                      ({"controller": "smc", "smc": [("lam1", 1.0)]}, r"^smc= must be a mapping")):
        with pytest.raises(ParameterError, match=match):
            scenario(1, "++", **kw)
    assert scenario(1, "++", controller="smc", smc={"lam1": 12.0}).controller.lambda_per_s[0] == 12.0


def test_jump_is_checked_for_its_kind():
    import numpy as np

    digital = scarapid.load_scenario("ngamsom-case1", {"controller.sample_time_s": 1e-3, "simulation.t_end": 0.01})
    pl = digital.plan
    jump = "ngamsom_sinusoid_pid_digital_jump"
    args = (pl.rhs, pl.timepts, pl.x0, pl.p)
    kw = {"u": pl.u, "breakpoints": pl.breaks, "options": pl.options}
    # (no jump is allowed: a controller outside the loop, e.g. an exported one, may update the memory)
    other = "ngamsom_lspb_pid_digital_jump"
    with pytest.raises(ParameterError, match=rf"^jump='{other}' is not the sample update of {pl.rhs}"):
        scarapid.simulate(*args, **kw, jump="ngamsom_lspb_pid_digital_jump")
    with pytest.raises(ParameterError, match=r"^jump must be the name of a generated jump map, got 7$"):
        scarapid.simulate(*args, **kw, jump=7)
    arm = scarapid.model("ngamsom")
    with pytest.raises(ParameterError, match=r"^jump='ngamsom_rhs': ngamsom_rhs has no sample update"):
        scarapid.simulate("ngamsom_rhs", [0, 0.1], [0.1, 0.2, 0, 0], arm, u=[0, 0], jump="ngamsom_rhs")  # was accepted
    assert np.array_equal(scarapid.simulate(*args, **kw, jump=jump).x, digital.run().x)


def test_the_step_limit_message_names_max_steps():
    with pytest.raises(scarapid.IntegrationError, match=(
            r"hit the step limit at step \d+ \(t = [\d.]+ s\): the step budget max_steps = 500 ran out before "
            r"t = 20 s; "
            r"raise max_steps \(\[simulation\] max_steps in a scenario\)")):
        scarapid.load_scenario("ngamsom-case1", {"simulation.max_steps": 500}).run()


def test_j_samples_off_the_grid_is_not_demanded_without_a_j_requirement():
    with pytest.raises(ParameterError, match=r"J_samples = 7\) are not on the output grid of 0.001 s"):
        scarapid.load_scenario("zhang", {"requirement.J_samples": 7})  # J_max_mm2 = 2.5 needs J
    m = scarapid.load_scenario("zhang", {"requirement.J_samples": 7, "requirement.J_max_mm2": None}).run().metrics
    ref = scarapid.load_scenario("zhang").run().metrics
    assert m["J_mm2"] is None and "J_samples = 7" in m["not_evaluated"]["J"]
    assert m["e_tf_mm"] == ref["e_tf_mm"] and m["max_e_mm"] == ref["max_e_mm"]  # e(t_f) is on the grid all the same
    assert m["requirement"] == {"e_tf": True} and m["requirement_met"] is True
