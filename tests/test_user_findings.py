"""Defects found by trying the command line as a user would, each reproduced first.

Ctrl-C and a full disk are one line with their exit codes, ``--set KEY=`` removes a key, a step
budget the compiled core cannot count and ``--rate-tol`` without ``--continuum`` are refused, and
``scarapid run`` shows the gains the run used.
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

    monkeypatch.setattr("scarapid.cli.json_writer", lambda data: full)
    code, _, err = run(capsys, "run", "--preset", "zhang", "--out", str(tmp_path / "o"))
    assert code == 2 and err.startswith("scarapid: error: No space left on device (") and len(err.splitlines()) == 1
    assert not (tmp_path / "o").exists()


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


def test_arms_scenarios_and_results_pickle_for_worker_processes():
    import pickle

    import numpy as np

    arm = scarapid.model("ngamsom", m_p=1.5)
    back = pickle.loads(pickle.dumps(arm))
    assert dict(back.params) == dict(arm.params) and dict(back.given) == dict(arm.given)
    assert back.convention == arm.convention and repr(back) == repr(arm)
    q = np.array([0.3, -0.7])
    assert np.array_equal(back.mass_matrix(q), arm.mass_matrix(q))
    assert dict(back.with_params(m1=9.0).params) == dict(arm.with_params(m1=9.0).params)
    sc = scarapid.load_scenario("zhang", {"payload.mass_kg": 2.0})
    sc2 = pickle.loads(pickle.dumps(sc))
    assert sc2.to_mapping() == sc.to_mapping()
    res, res2 = sc.run(), pickle.loads(pickle.dumps(sc.run()))
    assert res2.metrics == res.metrics and np.array_equal(res2.q, res.q)
    assert np.array_equal(sc2.run().q, res.q)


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
