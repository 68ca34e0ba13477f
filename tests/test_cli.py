"""The command line: version, info, report, and the error contract (exit 2, one line)."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import pytest

import scarapid
from scarapid import arms, cli

ARMS = Path(__file__).resolve().parent.parent / "examples" / "arms"


def run(*args):
    return subprocess.run([sys.executable, "-m", "scarapid.cli", *args], capture_output=True, text=True)


def test_version():
    proc = run("--version")
    assert proc.returncode == 0 and proc.stdout.strip() == f"scarapid {scarapid.__version__}"


def test_info_json_lists_models_parameters_and_digest():
    proc = run("info", "--json")
    assert proc.returncode == 0, proc.stderr
    data = json.loads(proc.stdout)
    assert data["manifest_digest"] == scarapid.DIGEST
    zhang = data["models"]["zhang"]
    L1 = next(p for p in zhang["params"] if p["name"] == "L1")
    assert L1["unit"] == "m" and L1["defaults"] == {"paper": 0.3, "physical": 0.3}
    assert "zhang_mass_matrix" in zhang["functions"]
    text = run("info").stdout
    assert "kg*m^2" in text and scarapid.DIGEST in text


def test_report_foundation_section(tmp_path):
    out = tmp_path / "results"
    assert cli.main(["report", "--out", str(out), "--only", "foundation", "--json"]) == 0
    metrics = json.loads((out / "metrics.json").read_text())
    assert metrics["manifest_digest"] == scarapid.DIGEST
    assert metrics["foundation"]["physical"]["energy_drift_rel_dopri5"] < 1e-8
    assert (out / "free_response.png").stat().st_size > 10_000
    assert "free_response.png" in (out / "report.md").read_text()


def test_errors_exit_2_with_one_line(tmp_path):
    proc = run("report", "--out", str(tmp_path / "r"), "--only", "nonsense")
    assert proc.returncode == 2
    assert proc.stderr.count("\n") == 1 and "invalid choice: 'nonsense'" in proc.stderr
    assert "Traceback" not in proc.stderr
    assert not (tmp_path / "r").exists()  # nothing written
    bad = ("run", "--preset", "zhang", "--set", "payload.mass_kg=-1", "--out", str(tmp_path / "r"))
    proc = run(*bad)
    assert proc.returncode == 2 and proc.stderr.count("\n") == 1 and "Traceback" not in proc.stderr
    assert not (tmp_path / "r").exists()
    debug = run("--debug", *bad)
    assert debug.returncode != 0 and "Traceback" in debug.stderr


def test_info_warns_when_casadi_differs_from_the_generator(monkeypatch, capsys):
    import casadi

    monkeypatch.setattr(casadi, "__version__", "0.0.1")
    assert cli.main(["info", "--json"]) == 0
    captured = capsys.readouterr()
    data = json.loads(captured.out)
    assert data["casadi_installed"] == "0.0.1" and len(data["warnings"]) == 1
    assert "differs from 3." in captured.err


def test_phase_values_starting_with_a_dash_work_as_separate_arguments():
    for phase in ("-+", "--"):
        proc = run("ngamsom", "simulate", "--case", "2", "--phase", phase, "--json")
        assert proc.returncode == 0, proc.stderr
        assert json.loads(proc.stdout)["phase"] == phase


# ---- scarapid arm info | urdf -------------------------------------------------------------------
def test_arm_cli_info_and_urdf_round_trip(tmp_path: Path) -> None:
    """``arm info`` reports the example's four joints; ``arm urdf`` writes the committed URDF byte for byte."""
    pytest.importorskip("yourdfpy")
    from scarapid.cli import main

    toml = ARMS / "scara4.toml"
    out = tmp_path / "new" / "scara4.urdf"
    assert main(["arm", "urdf", str(toml), "--out", str(out), "--quiet"]) == 0
    assert out.read_text() == (ARMS / "scara4.urdf").read_text()
    proc = subprocess.run([sys.executable, "-m", "scarapid.cli", "arm", "info", str(out), "--json"],
                          capture_output=True, text=True, check=True)
    data = json.loads(proc.stdout)
    assert data["n_joints"] == 4 and data["kinds"] == ["revolute", "revolute", "prismatic", "revolute"]
    assert data["units"] == ["rad", "rad", "m", "rad"]
    assert data["digest"] == arms.load(toml).digest()
    assert data["link_mass_kg"] == pytest.approx(sum(j.inertial.mass_kg for j in arms.load(toml).joints
                                                     if j.inertial is not None), rel=1e-15)


def test_arm_cli_urdf_refuses_a_directory_and_keeps_the_old_file(tmp_path: Path) -> None:
    """``--out`` must name a .urdf file; a failing read leaves an existing file as it was."""
    from scarapid.cli import main

    assert main(["arm", "urdf", str(ARMS / "scara4.toml"), "--out", str(tmp_path)]) == 2
    dest = tmp_path / "arm.urdf"
    dest.write_text("old")
    bad = tmp_path / "bad.toml"
    bad.write_text("[arm]\n[[arm.joints]]\nname = 'j1'\nkind = 'revolute'\nmass_kg = -1.0\n")
    assert main(["arm", "urdf", str(bad), "--out", str(dest)]) == 2
    assert dest.read_text() == "old" and sorted(p.name for p in tmp_path.iterdir()) == ["arm.urdf", "bad.toml"]
