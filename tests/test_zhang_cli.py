"""``scarapid zhang ...``: JSON contract, exit code 2 on bad input, nothing written to --out."""

import json

import pytest

from scarapid.cli import main
from scarapid.zhang import config


def run(capsys, *argv):
    code = main(list(argv))
    out, err = capsys.readouterr()
    return code, out, err


def test_simulate_json_contract(capsys, tmp_path):
    code, out, _ = run(capsys, "zhang", "simulate", "--json", "--out", str(tmp_path / "o"))
    assert code == 0
    d = json.loads(out)
    assert d["gains"] == {"KP": [9.003, 3.937], "KI": [72.997, 31.917], "KD": [0.302, 0.076]}
    for k in ("e_tf_mm", "J_mm2", "max_e_mm"):
        assert isinstance(d[k], float) and d[k] > 0
    assert set(d["requirement_met"]) == {"e_tf", "J"}
    assert d["requirement_met"]["e_tf"] == (d["e_tf_mm"] <= 2.5)
    assert d["requirement_met"]["J"] == (d["J_mm2"] <= 2.5)
    files = sorted(p.name for p in (tmp_path / "o").iterdir())
    assert files == [
        "zhang_error.png",
        "zhang_joints.png",
        "zhang_path.png",
        "zhang_simulate.json",
        "zhang_x.png",
    ]
    assert json.loads((tmp_path / "o" / "zhang_simulate.json").read_text()) == d


def test_paper_start_is_rejected(capsys, tmp_path):
    out_dir = tmp_path / "never"
    code, _, err = run(capsys, "zhang", "simulate", "--start", "0.508", "0.254", "--out", str(out_dir))
    assert code == 2
    assert "17.96 mm beyond reach" in err
    assert not out_dir.exists()


NAN_TOML = "[pid]\nKP = [nan, 3.937]\n"
UNKNOWN_TOML = "[pid]\nKX = [1.0, 2.0]\n"


@pytest.mark.parametrize(
    ("args", "toml", "match"),
    [
        (["--v", "0.3"], None, "not admissible"),
        (["--t-b", "0.6"], None, "blend time"),
        (["--t-f", "0"], None, "t_f must be > 0"),
        (["--start", "0.3", "0.02", "--end", "-0.3", "0.02"], None, "inside the inner limit"),
        (["--start", "-0.3", "0.05", "--end", "0.3", "0.05"], None, "singular pose"),
        (["--start", "0.2", "0.2", "--end", "0.6", "0.0"], None, "leaves the workspace at t = 0.76"),
        (["--set", "drive.J_eff=[-0.006, 0.0026]"], None, "J_eff"),
        (["--set", "drive.B_eff=[0.0, 0.1]"], None, "B_eff"),
        (["--set", "pid.KI=[0, 31.9]"], None, "K_I"),
        (["--set", "pid.KD=[-0.3, 0.07]"], None, "K_D"),
        ([], NAN_TOML, "must be finite"),
        ([], UNKNOWN_TOML, "unknown config key"),
        (["--set", "simulation.bogus=1"], None, "unknown config key"),
        (["--dt", "0.01", "--N", "100"], None, "diverged at step"),
    ],
)
def test_bad_input_exits_2_and_writes_nothing(capsys, tmp_path, args, toml, match):
    extra = []
    if toml is not None:
        f = tmp_path / "user.toml"
        f.write_text(toml)
        extra = ["--config", str(f)]
    out_dir = tmp_path / "out"
    code, out, err = run(capsys, "zhang", "simulate", *args, *extra, "--out", str(out_dir))
    assert code == 2, out
    assert match in err and err.startswith("scarapid: error:") and len(err.strip().splitlines()) == 1
    assert not out_dir.exists()


def test_design_json(capsys):
    code, out, _ = run(capsys, "zhang", "design", "--json")
    assert code == 0
    d = json.loads(out)
    assert max(d["rel_diff_vs_printed"]["KP"] + d["rel_diff_vs_printed"]["KI"]) < 2e-3
    assert d["back_out_design"]["p"] == pytest.approx([30, 30], rel=1e-9)
    assert d["back_out_design"]["zeta"] == pytest.approx([0.9, 0.9], rel=1e-9)
    assert d["back_out_design"]["omega_n"] == pytest.approx([20, 20], rel=1e-9)
    assert d["J_m_kg_m2"] > 0 and 0 < d["r"] < 1


def test_load_study_json(capsys, tmp_path):
    code, out, _ = run(
        capsys,
        "zhang",
        "load-study",
        "--json",
        "--set",
        "load_study.n_m3=5",
        "--set",
        "load_study.m3_max=120.0",
        "--out",
        str(tmp_path),
    )
    assert code == 0
    d = json.loads(out)
    c = d["critical_m3_kg"]
    assert len(c["routh"]) == 2 and c["coupled_linear_at_rest_end"] > 0
    lo, hi = c["nonlinear_bracket"]
    assert lo < hi
    assert (tmp_path / "zhang_load.png").exists()


def test_tune_json(capsys):
    code, out, _ = run(
        capsys,
        "zhang",
        "tune",
        "--json",
        "--set",
        "tuner.maxiter=4",
        "--set",
        "tuner.popsize=5",
        "--set",
        "tuner.robust_n=3",
        "--threads",
        "1",
    )
    assert code == 0
    d = json.loads(out)
    assert set(d["gains"]) == {"KP", "KI", "KD"} and set(d["design"]) == {"p", "zeta", "omega_n"}
    assert set(d["requirement_met"]) == {"e_tf", "J"}
    for k in ("e_tf_mm", "J_mm2", "max_e_mm", "margin"):
        assert isinstance(d[k], float)


def test_preset_is_package_data_and_overridable(tmp_path):
    cfg = config.preset()
    assert cfg["trajectory"]["start"] == [0.48, 0.254]
    f = tmp_path / "u.toml"
    f.write_text("[trajectory]\nv = 0.5\n")
    c = config.load(f)
    assert "t_b" not in c["trajectory"] and c["trajectory"]["v"] == 0.5
    setup = config.scenario(c)
    assert setup.reference.path().t_b == pytest.approx(1.0 - 0.353 / 0.5)
