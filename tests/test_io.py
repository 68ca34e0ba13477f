"""Outputs are all or nothing; filesystem problems and bad arguments stop before any computation.

Also the `run` and `presets` commands and the defects found trying the package as a new user would.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys

import pytest

from scarapid import ParameterError
from scarapid._io import write_outputs
from scarapid.cli import main


def run(capsys, *argv):
    code = main(list(argv))
    out, err = capsys.readouterr()
    return code, out, err


def snapshot(d):
    return {p.relative_to(d).as_posix(): p.read_bytes() for p in sorted(d.rglob("*")) if p.is_file()}


def test_a_writer_failing_midway_leaves_the_old_directory_byte_identical(tmp_path):
    out = tmp_path / "results"
    write_outputs(out, {"a.json": lambda p: p.write_text("old a"), "sub/b.txt": lambda p: p.write_text("old b")})
    (out / "mine.txt").write_text("a file the user put there")
    before = snapshot(out)

    def boom(path):
        path.write_text("half")
        raise RuntimeError("disk full")

    with pytest.raises(RuntimeError, match="disk full"):
        write_outputs(out, {"a.json": lambda p: p.write_text("new a"), "c.png": boom})
    assert snapshot(out) == before
    assert sorted(p.name for p in tmp_path.iterdir()) == ["results"]  # no temporary directory left
    write_outputs(out, {"a.json": lambda p: p.write_text("new a")})
    after = snapshot(out)
    assert after["a.json"] == b"new a" and after["mine.txt"] == b"a file the user put there"
    assert after["sub/b.txt"] == b"old b"  # files this call does not write are carried over


def test_a_failed_command_leaves_previous_results_untouched(capsys, tmp_path, monkeypatch):
    out = tmp_path / "o"
    assert run(capsys, "zhang", "simulate", "--out", str(out))[0] == 0
    before = snapshot(out)
    from scarapid import _io

    def failing(draw, dpi=110):
        def write(path):
            raise ParameterError("cannot draw")

        return write

    monkeypatch.setattr("scarapid.zhang.study.figure_writer", failing)
    code, _, err = run(capsys, "zhang", "simulate", "--m3", "3.0", "--out", str(out))
    assert code == 2 and "cannot draw" in err
    assert snapshot(out) == before
    assert _io  # the module that owns the writer


@pytest.mark.parametrize(
    "argv",
    [
        ["zhang", "simulate"],
        ["zhang", "design"],
        ["ngamsom", "design"],
        ["ngamsom", "bounds"],
        ["run", "--preset", "zhang"],
        ["report", "--only", "foundation"],
    ],
)
def test_filesystem_problems_stop_before_computing(capsys, tmp_path, argv):
    afile = tmp_path / "file"
    afile.write_text("x")
    ro = tmp_path / "ro"
    ro.mkdir()
    os.chmod(ro, 0o500)
    try:
        for out, match in (("", "needs a directory name"), (str(afile), "is not a directory"),
                           (str(afile / "sub"), "is not a directory"), (str(ro / "o"), "is not writable")):
            if match == "is not writable" and os.geteuid() == 0:
                continue  # root writes anywhere
            code, _, err = run(capsys, *argv, "--out", out)
            assert code == 2 and match in err and len(err.strip().splitlines()) == 1, (out, err)
    finally:
        os.chmod(ro, 0o700)
    assert afile.read_text() == "x"


def test_config_that_is_a_directory_or_not_utf8(capsys, tmp_path):
    code, _, err = run(capsys, "zhang", "simulate", "--config", str(tmp_path))
    assert code == 2 and "is a directory" in err
    bad = tmp_path / "latin1.toml"
    bad.write_bytes("[arm]\nm1 = 10.0 # caf\xe9\n".encode("latin-1"))
    code, _, err = run(capsys, "zhang", "simulate", "--config", str(bad))
    assert code == 2 and "not UTF-8" in err
    code, _, err = run(capsys, "run", str(bad))
    assert code == 2 and "not UTF-8" in err


def test_run_and_presets_commands(capsys, tmp_path):
    code, out, _ = run(capsys, "presets", "--json")
    assert code == 0 and {"zhang", "ngamsom-case1", "ngamsom-case2"} <= set(json.loads(out)["presets"])
    code, out, _ = run(capsys, "presets")
    assert code == 0 and len([ln for ln in out.splitlines() if ln.startswith(("zhang", "ngamsom"))]) >= 3
    code, out, _ = run(capsys, "run", "--preset", "zhang", "--set", "payload.mass_kg=3.0", "--json",
                       "--out", str(tmp_path / "r"))
    d = json.loads(out)
    assert code == 0 and d["scenario"]["payload"]["mass_kg"] == 3.0
    for k in ("e_tf_mm", "J_mm2", "max_abs_e_rad", "max_abs_tau_Nm", "t_enter_band_s", "requirement_met"):
        assert k in d["metrics"]
    assert sorted(p.name for p in (tmp_path / "r").iterdir()) == ["zhang.json", "zhang.png"]
    code, _, err = run(capsys, "run", "--preset", "zhang", "--set", "payload.mass=3.0")
    assert code == 2 and "[payload]: unknown key 'mass'" in err
    code, _, err = run(capsys, "run")
    assert code == 2 and "--preset" in err


@pytest.mark.parametrize(
    ("argv", "match"),
    [
        (["zhang", "load-study", "--set", "load_study.tol=1e-15"], "below what the bisection can resolve"),
        (["zhang", "simulate", "--set", "simulation.dt=[0.001]"], "[simulation] dt must be a number"),
        (["zhang", "simulate", "--set", "evaluation.N=[1000]"], "[evaluation] N must be an integer"),
        (["zhang", "simulate", "--set", "drive.J_eff_m3=[2.0]"], "[drive] J_eff_m3 must be a number"),
        (["zhang", "simulate", "--set", "arm.m1=[10.0]"], "[arm] m1 must be a number"),
        (["zhang", "simulate", "--set", "simulation.dt=1e-9"], "more than [simulation] max_steps"),
        (["zhang", "simulate", "--t-b", "1e-300"], "[trajectory] t_b = 1e-300 s is too short"),
        (["zhang", "simulate", "--t-f", "100000"], "[trajectory] t_f = 100000 s with dt"),
        (["zhang", "tune", "--set", "tuner.seed=-1"], "[tuner] seed must be >= 0"),
        (["ngamsom", "design", "--eta", "1e308"], "overflows"),
        (["zhang", "design", "--start", "0.508", "0.254"], "unrecognized arguments: --start"),
    ],
)
def test_defects_a_new_user_hit_are_one_line_errors(argv, match):
    proc = subprocess.run([sys.executable, "-m", "scarapid.cli", *argv], capture_output=True, text=True, timeout=60)
    assert proc.returncode == 2, proc.stdout
    assert match in proc.stderr and len(proc.stderr.strip().splitlines()) <= 2, proc.stderr
    assert "Traceback" not in proc.stderr


def test_out_empty_is_an_error_in_every_command(capsys):
    for argv in (["zhang", "tune"], ["ngamsom", "grid"], ["ngamsom", "simulate"], ["run", "--preset", "zhang"],
                 ["report"]):
        code, _, err = run(capsys, *argv, "--out", "")
        assert code == 2 and "--out needs a directory name" in err


def test_python_api_errors_name_the_argument():
    import numpy as np

    import scarapid
    from scarapid.ngamsom.simulate import paper_metrics
    from scarapid.ngamsom.simulate import run as ngamsom_run

    with pytest.raises(ParameterError, match="substeps must be a positive integer"):
        ngamsom_run(1, "++", method="rk4", substeps=0.5)
    with pytest.raises(ParameterError, match="metrics need a horizon beyond 6 s"):
        paper_metrics(ngamsom_run(1, "++", t_end=5.0))
    with pytest.raises(ParameterError, match="branch must be"):
        scarapid.model("zhang").ik([0.4, 0.1], branch=np.array([1]))
    with pytest.raises(ParameterError, match="unknown smc parameter 'lamda1'"):
        ngamsom_run(1, "++", controller="smc", smc={"lamda1": 99})
    with pytest.raises(scarapid.WorkspaceError, match=r"lies 0\.0003 mm beyond reach"):
        scarapid.model("zhang").ik([0.5500003, 0.0])


def test_a_missing_optional_package_is_a_one_line_error(capsys, monkeypatch):
    monkeypatch.setitem(sys.modules, "control", None)  # import control now raises ImportError
    code, _, err = run(capsys, "zhang", "design")
    assert code == 2 and "the package 'control' is not installed" in err
    assert "pip install control" in err and len(err.strip().splitlines()) == 1
