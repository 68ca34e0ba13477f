"""The ``scarapid ngamsom`` commands: JSON contract and bad input (exit code 2, nothing written)."""

import json

import numpy as np
import pytest

from scarapid import cli
from scarapid.ngamsom import paper


def run_json(capsys, *argv):
    assert cli.main(["ngamsom", *argv, "--json"]) == 0
    return json.loads(capsys.readouterr().out)


def test_design_json(capsys):
    d = run_json(capsys, "design", "--rho", "3", "--eta", "90")
    K = np.array(d["K"])
    assert K.shape == (2, 6)
    assert np.all(np.abs(K - paper.K) <= np.maximum(0.01 * np.abs(paper.K), 0.5))
    assert isinstance(d["abar_hurwitz"], bool) and d["abar_hurwitz"]
    assert d["max_eig_Z"] > 0  # correct sign: the printed box is not certified


def test_bounds_json(capsys):
    d = run_json(capsys, "bounds", "--mp-max", "4.14")
    assert np.array(d["A_nominal"]).shape == (2, 3) and np.array(d["B_nominal"]).shape == (2, 2)
    assert np.array(d["A_width"]).shape == (2, 3) and np.array(d["B_width"]).shape == (2, 2)
    assert len(d["sampled_min"]) == len(d["refined_max"]) == 10
    np.testing.assert_allclose(d["B_width"], paper.TABLE2, atol=0.05)


def test_grid_json_and_files(capsys, tmp_path):
    d = run_json(capsys, "grid", "--n-rho", "6", "--n-eta", "5", "--sign", "paper", "--out", str(tmp_path))
    Z = np.array(d["max_eig_Z"])
    assert Z.shape == (6, 5) and len(d["rho"]) == 6 and len(d["eta"]) == 5
    assert d["min_max_eig_Z"] == pytest.approx(Z.min())
    assert (tmp_path / "ngamsom_surface.png").stat().st_size > 1000
    assert json.loads((tmp_path / "ngamsom_grid.json").read_text())["min_max_eig_Z"] == d["min_max_eig_Z"]


def test_simulate_json(capsys):
    d = run_json(capsys, "simulate", "--case", "2", "--phase=-+")
    assert set(
        ["t_enter_band_s", "max_e_after_6s_rad", "max_Tc_Nm", "max_Tc_after_0p5s_Nm", "max_Tc_after_6s_Nm"]
    ) <= set(d)
    assert len(d["max_e_after_6s_rad"]) == 2 and len(d["max_Tc_Nm"]) == 2
    # the peak includes the initial torque -K x(0) (and with this phase exceeds it later)
    assert d["max_Tc_Nm"][0] >= abs(paper.K[0, 2:4] @ [0.05, 0.05]) - 1e-12
    assert d["max_Tc_after_6s_Nm"][0] <= d["max_Tc_after_0p5s_Nm"][0] <= d["max_Tc_Nm"][0]


@pytest.mark.parametrize(
    "argv,match",
    [
        (["design", "--rho", "0"], "rho must be > 0"),
        (["design", "--rho", "-2"], "rho must be > 0"),
        (["design", "--eta", "0.5"], "eta must be >= 1"),
        (["grid", "--n-rho", "0"], "n-rho"),
        (["grid", "--rho-min", "nan"], "finite"),
        (["grid", "--eta-min", "0.5"], "eta must be >= 1"),
        (["grid", "--rho-min", "0"], "rho must be > 0"),
        (["bounds", "--mp-max", "-1"], "m_p,max must be >= 0"),
        (["bounds", "--mp-max", "inf"], "finite"),
        (["simulate", "--phase", "+x"], "phase"),
        (["simulate", "--case", "3"], "case"),
        (["simulate", "--gain", "other"], "gain"),
        (["design", "--data", "mine"], "data"),
        (["design", "--sign", "minus"], "sign"),
    ],
)
def test_bad_input_exit_2_and_nothing_written(capsys, tmp_path, argv, match):
    out = tmp_path / "out"
    assert cli.main(["ngamsom", *argv, "--out", str(out)]) == 2
    err = capsys.readouterr().err
    assert match in err and err.count("\n") == 1
    assert not out.exists()


def test_simulate_with_a_design_gain(capsys):
    from scarapid.ngamsom.design import design

    d = run_json(capsys, "simulate", "--case", "2", "--gain", "design", "--rho", "2", "--eta", "40")
    np.testing.assert_allclose(d["K"], design(2, 40).K, rtol=1e-12)
    # the design gain was the one simulated: T_c(0) = -K x(0) is part of the peak
    assert d["max_Tc_Nm"][0] >= abs(np.array(d["K"])[0, 2:4] @ [0.05, 0.05]) - 1e-12
    assert d["gain"] == "design"


def test_certify_json(capsys):
    d = run_json(capsys, "certify", "--rho", "3", "--eta", "90", "--sign", "paper", "--no-lmi")
    assert d["vertex"]["vertex_max_eig"] <= d["design"]["max_eig_Z"] < 0
    assert d["frozen_corners"]["n_unstable"] == 0 and d["floquet"]["stable"]
    d = run_json(capsys, "certify", "--no-lmi")
    assert d["frozen_corners"]["no_certificate_possible"] and d["design"]["max_eig_Z"] > 0


@pytest.mark.parametrize(
    "argv,phase", [(["--phase=--"], "--"), (["--phase", "mp"], "-+"), (["--phase=+-"], "+-")]
)
def test_phase_spellings(capsys, argv, phase):
    d = run_json(capsys, "simulate", "--case", "2", *argv)
    assert d["phase"] == phase
