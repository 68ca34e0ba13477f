"""The robust chain on any scenario: its error linearisation, its declared operating set, the designs on it.

``Scenario.error_linearization`` is checked against the Ngamsom paper's own generated error dynamics
(a second CasADi formulation, Eq. 2-4 typed for that arm) and, on Zhang's arm, against central finite
differences of the arm's forward dynamics. The ``[uncertainty]`` section is checked as every section
is (strict loading, round trips, pickling), plus: a run ignores it bit for bit, and the Riccati design
reads it (the box it designs on contains random samples of the declared set).
"""

from __future__ import annotations

import pickle

import numpy as np
import pytest

import scarapid
from scarapid.design import operating_set
from scarapid.errors import ParameterError
from scarapid.ngamsom import error_dynamics


# ---- item 1: the error linearisation -----------------------------------------------------------------
@pytest.mark.parametrize("preset", ["ngamsom-case1", "ngamsom-case2"])
def test_error_linearization_is_the_paper_error_dynamics_on_the_ngamsom_presets(preset):
    sc = scarapid.load_scenario(preset)
    t = np.linspace(0.0, 4 * np.pi, 97)
    mp = 1.035 * (np.sin(t) + 1.0)  # the presets' payload, m_p(t) = 0.3 m2 (sin t + 1)
    A0, B0 = error_dynamics.linearization(t, mp)
    A, B = sc.error_linearization(t)  # the scenario's own payload at t
    assert A.shape == (97, 6, 6) and B.shape == (97, 6, 2)
    np.testing.assert_allclose(A, A0, rtol=1e-12, atol=1e-12 * np.abs(A0).max())
    np.testing.assert_allclose(B, B0, rtol=1e-12, atol=1e-12 * np.abs(B0).max())
    other = np.linspace(0.0, 5.0, t.size)  # any payload, given
    A0, B0 = error_dynamics.linearization(t, other)
    A, B = sc.error_linearization(t, payload_kg=other)
    np.testing.assert_allclose(A, A0, rtol=1e-12, atol=1e-12 * np.abs(A0).max())
    np.testing.assert_allclose(B, B0, rtol=1e-12, atol=1e-12 * np.abs(B0).max())
    a, b = sc.error_linearization(1.25)  # a scalar time: one matrix each
    assert a.shape == (6, 6) and b.shape == (6, 2)


def _fd_error_dynamics(arm, sc, t, h=1e-6):
    """A's lower block and B's by central differences of the arm's forward dynamics along q_d(t), zero torque."""
    ref = sc.reference_at([t])
    q, qd, tau = ref["q_d"][0], ref["q_d_dot"][0], np.zeros(2)
    lower_q, lower_qd, b = np.zeros((2, 2)), np.zeros((2, 2)), np.zeros((2, 2))
    for k in range(2):
        d = np.zeros(2)
        d[k] = h
        lower_q[:, k] = (arm.forward_dynamics(q + d, qd, tau) - arm.forward_dynamics(q - d, qd, tau)) / (2 * h)
        lower_qd[:, k] = (arm.forward_dynamics(q, qd + d, tau) - arm.forward_dynamics(q, qd - d, tau)) / (2 * h)
        b[:, k] = -(arm.forward_dynamics(q, qd, tau + d) - arm.forward_dynamics(q, qd, tau - d)) / (2 * h)
    return lower_q, lower_qd, b


@pytest.mark.parametrize("params", [None, {"m1": 9.0, "L2": 0.33}])
def test_error_linearization_on_zhang_is_the_finite_difference_of_the_forward_dynamics(params):
    sc = scarapid.load_scenario("zhang")
    mp = 2.0  # the preset's constant payload; its inertia is the arm's I_p (no rule on Zhang's arm)
    arm = scarapid.model("zhang", m_p=mp, **(params or {}))
    assert arm.params["I_p"] == sc.arm.params["I_p"]
    for t in (0.05, 0.3, 0.5, 0.8):
        A, B = sc.error_linearization(t, params=params)
        lq, lqd, b = _fd_error_dynamics(arm, sc, t)
        # e = q_d - q: e_ddot = q_d_ddot - f(q, q_dot, tau), so d e_ddot / d e = +df/dq
        scale = max(np.abs(lq).max(), 1.0)
        np.testing.assert_allclose(A[4:6, 2:4], lq, rtol=0, atol=1e-6 * scale)
        np.testing.assert_allclose(A[4:6, 4:6], lqd, rtol=0, atol=1e-6 * max(np.abs(lqd).max(), 1.0))
        np.testing.assert_allclose(B[4:6], b, rtol=1e-7)
        np.testing.assert_array_equal(A[0:4, 2:6], np.eye(4))  # the integrators and e_dot
        np.testing.assert_array_equal(A[:, 0:2], 0.0)
        np.testing.assert_array_equal(B[0:4], 0.0)


def test_error_linearization_refuses_bad_params_and_payloads():
    sc = scarapid.load_scenario("zhang")
    with pytest.raises(ParameterError, match="params: model 'zhang' has no parameter 'mass1'"):
        sc.error_linearization(0.1, params={"mass1": 3.0})
    with pytest.raises(ParameterError, match="payload's m_p is given by payload_kg"):
        sc.error_linearization(0.1, params={"m_p": 3.0})
    with pytest.raises(ParameterError, match="params: .*m1.* must be > 0"):
        sc.error_linearization(0.1, params={"m1": -1.0})
    with pytest.raises(ParameterError, match="params m1 must be finite"):
        sc.error_linearization(0.1, params={"m1": float("nan")})
    with pytest.raises(ParameterError, match="payload_kg must be >= 0 kg"):
        sc.error_linearization([0.1, 0.2], payload_kg=[1.0, -0.5])
    with pytest.raises(ParameterError, match="payload_kg has 3 values for 2 times"):
        sc.error_linearization([0.1, 0.2], payload_kg=[1.0, 2.0, 3.0])


# ---- item 2: the [uncertainty] section ----------------------------------------------------------------
ZHANG_SET = {"payload_kg": [0.0, 4.0], "relative": {"m1": 0.1, "m2": 0.1}, "absolute": {"L2": [0.28, 0.32]},
             "window_s": [0.0, 1.0]}


def same_run(a, b):
    assert a.t.tobytes() == b.t.tobytes() and a.x.tobytes() == b.x.tobytes()
    np.testing.assert_equal(a.metrics, b.metrics)


@pytest.mark.parametrize(("preset", "extra"), [("zhang", {}), ("ngamsom-case1", {"simulation.t_end": 3.0})])
def test_a_run_ignores_the_uncertainty_section_bit_for_bit(preset, extra):
    plain = scarapid.load_scenario(preset, extra)
    declared = scarapid.load_scenario(preset, {**extra, "uncertainty": {"payload_kg": [0.0, 4.0],
                                                                      "relative": {"m1": 0.1}}})
    assert declared.plan.p.tobytes() == plain.plan.p.tobytes() and declared.plan.rhs == plain.plan.rhs
    same_run(declared.run(), plain.run())


def test_the_uncertainty_section_loads_from_toml_and_round_trips(tmp_path):
    from importlib import resources

    preset = resources.files("scarapid.scenario").joinpath("presets", "zhang.toml").read_text()
    text = (
        "\n[uncertainty]\npayload_kg = [0.0, 4.0]\nrelative = {m1 = 0.1, m2 = 0.1}\n"
        "absolute = {L2 = [0.28, 0.32]}\nwindow_s = [0.0, 1.0]\n"
    )
    assert "uncertainty" not in scarapid.load_scenario("zhang").to_mapping()  # absent: the mapping as before
    path = tmp_path / "robust.toml"
    path.write_text(preset + text)
    sc = scarapid.load_scenario(path)
    unc = sc.uncertainty
    assert unc.payload_kg == (0.0, 4.0) and unc.relative == (("m1", 0.1), ("m2", 0.1))
    assert unc.absolute == (("L2", (0.28, 0.32)),) and unc.window_s == (0.0, 1.0)
    assert sc.to_mapping()["uncertainty"] == ZHANG_SET
    again = scarapid.Scenario.from_mapping(sc.to_mapping())
    assert again.uncertainty == unc and again.to_mapping() == sc.to_mapping()
    back = pickle.loads(pickle.dumps(sc))
    assert back == sc and back.to_mapping() == sc.to_mapping()
    changed = sc.with_({"uncertainty.relative": {"m1": 0.2}})
    assert changed.uncertainty.relative == (("m1", 0.2),) and changed.uncertainty.payload_kg == (0.0, 4.0)
    assert sc.with_({"payload.mass_kg": 3.0}).uncertainty == unc  # another section's change keeps it
    dict_sc = scarapid.load_scenario("zhang", {"uncertainty": ZHANG_SET})
    assert dict_sc.uncertainty == unc
    batch = scarapid.run_batch(scarapid.load_scenario("zhang"), {"uncertainty.payload_kg": [[0.0, 1.0], [0.0, 2.0]]},
                               signals=False)
    assert [s.uncertainty.payload_kg for s in batch.scenarios] == [(0.0, 1.0), (0.0, 2.0)]


@pytest.mark.parametrize(
    ("change", "message"),
    [
        ({"payload_kg": [2.0, 1.0]}, r"\[uncertainty\] payload_kg = \[2, 1\] kg is empty"),
        ({"payload_kg": []}, r"\[uncertainty\] payload_kg must be a list of 2 numbers.*got 0"),
        ({"payload_kg": [-1.0, 1.0]}, r"\[uncertainty\] payload_kg must be >= 0 kg"),
        ({"payload_kg": [0.0, float("inf")]}, r"\[uncertainty\] payload_kg\[1\] must be finite"),
        ({"relative": {"m9": 0.1}}, r"\[uncertainty\] relative.m9: model 'zhang' has no parameter 'm9'; valid: L1"),
        ({"relative": {"m_p": 0.1}}, r"\[uncertainty\] relative.m_p: the payload's m_p is set by .* payload_kg"),
        ({"relative": {"m1": 1.5}}, r"\[uncertainty\] relative.m1: at its lower end m1 = -5 kg: .*must be > 0"),
        ({"relative": {"m1": -0.1}}, r"\[uncertainty\] relative.m1 = -0.1 must be >= 0"),
        ({"relative": {"m1": float("nan")}}, r"\[uncertainty\] relative.m1 must be finite"),
        ({"relative": [0.1]}, r"\[uncertainty\] relative must be a table of numbers by name"),
        ({"absolute": {"m2": [-1.0, 5.0]}}, r"\[uncertainty\] absolute.m2: at its lower end m2 = -1 kg"),
        ({"absolute": {"L1": [0.5, 0.4]}}, r"\[uncertainty\] absolute.L1 = \[0.5, 0.4\] is empty"),
        ({"absolute": {"Lc1": [0.1, 0.9]}}, r"\[uncertainty\] absolute.Lc1: at its upper end .*outside link 1"),
        ({"absolute": {"m1": [9.0, 11.0]}, "relative": {"m1": 0.1}}, r"\[uncertainty\] m1 is in both"),
        ({"window_s": [0.0, 5.0]}, r"\[uncertainty\] window_s = \[0, 5\] s ends after the horizon t_end = 1 s"),
        ({"window_s": [0.6, 0.2]}, r"\[uncertainty\] window_s = \[0.6, 0.2\] s is empty"),
        ({"window_s": [-0.1, 0.2]}, r"\[uncertainty\] window_s must be >= 0 s"),
        ({"spread": 1.0}, r"\[uncertainty\]: unknown key 'spread'"),
    ],
)
def test_bad_uncertainty_is_refused_naming_the_key(change, message):
    with pytest.raises(ParameterError, match=message):
        scarapid.load_scenario("zhang", {"uncertainty": change})
    base = scarapid.load_scenario("zhang")
    with pytest.raises(ParameterError, match=message):
        base.with_(uncertainty=change)
    assert base.uncertainty == scarapid.load_scenario("zhang").uncertainty  # nothing changed


# ---- item 6 (sampled): the Riccati design on the declared set ------------------------------------------
def test_search_extrema_samples_and_refines_along_further_axes():
    def values(t, mp, P):
        return np.column_stack([np.sin(t) * (1 + mp) * P[:, 0], P[:, 1] ** 2 - 1.0])

    ext = operating_set.search_extrema(values, (0.0, 6.0), (0.0, 1.0), n_t=7, n_mp=3, axes=[(-1.0, 2.0), (-1.0, 1.0)])
    np.testing.assert_allclose([ext.minimum[0], ext.maximum[0]], [-4.0, 4.0], rtol=1e-9)  # sin t = -1, p = 2
    np.testing.assert_allclose([ext.minimum[1], ext.maximum[1]], [-1.0, 0.0], atol=1e-9)  # p2 = 0 is a sample
    assert ext.argmax.shape == (2, 4)
    np.testing.assert_allclose(ext.argmax[0], [np.pi / 2, 1.0, 2.0, ext.argmax[0, 3]], atol=1e-5)


def riccati(sc):
    return scarapid.load_scenario(sc, {"controller": {"kind": "pid", "design": "riccati", "rho": 3.0, "eta": 90.0}})


def test_a_declared_set_equal_to_the_default_gives_the_same_design_bit_for_bit():
    for preset, unc in (("ngamsom-case1", {"payload_kg": [0.0, 2.07], "window_s": [0.0, 2 * np.pi]}),
                        ("zhang", {"payload_kg": [2.0, 2.0], "window_s": [0.0, 1.0]})):
        design = {"controller.K": None, "controller.design": "riccati", "controller.rho": 3.0, "controller.eta": 90.0}
        plain = riccati(preset) if preset != "ngamsom-case1" else scarapid.load_scenario(preset, design)
        declared = plain.with_(uncertainty=unc)
        a, b = plain.riccati_design(3.0, 90.0), declared.riccati_design(3.0, 90.0)
        assert a.bounds.mp_range_kg == b.bounds.mp_range_kg and a.bounds.window_s == b.bounds.window_s
        assert a.K.tobytes() == b.K.tobytes() and a.max_eig_Z == b.max_eig_Z
        assert plain.controller.gain(plain).tobytes() == declared.controller.gain(declared).tobytes()


def test_the_riccati_design_covers_the_declared_payload_range_and_parameter_intervals(rng):
    sc = riccati("zhang").with_(uncertainty={"payload_kg": [0.0, 4.0], "relative": {"m1": 0.1, "m2": 0.1}})
    d = sc.riccati_design(3.0, 90.0)
    assert d.to_dict()["mp_range_kg"] == [0.0, 4.0] and d.to_dict()["param_ranges"] == {"m1": [9.0, 11.0],
                                                                                            "m2": [4.5, 5.5]}
    point = riccati("zhang").riccati_design(3.0, 90.0)  # the preset's own set: m_p = 2 kg only
    assert not np.allclose(d.K, point.K)
    lo, hi = d.bounds.minimum, d.bounds.maximum
    assert np.all(lo <= point.bounds.minimum) and np.all(hi >= point.bounds.maximum)  # a wider box
    # 200 random points of the declared set: every candidate element inside the box the design used
    elements = operating_set.CANDIDATES
    for _ in range(200):
        t, mp = rng.uniform(0.0, 1.0), rng.uniform(0.0, 4.0)
        m1, m2 = rng.uniform(9.0, 11.0), rng.uniform(4.5, 5.5)
        A, B = sc.error_linearization([t], payload_kg=[mp], params={"m1": m1, "m2": m2})
        v = operating_set.element_values(A, B, elements)[0]
        slack = 1e-9 * np.maximum(np.abs(lo), np.abs(hi)) + 1e-12
        assert np.all(v >= lo - slack) and np.all(v <= hi + slack)
    assert sc.controller.gain(sc).tobytes() == d.K.tobytes()  # the run uses that design


# ---- items 3 and 4: the commands -------------------------------------------------------------------------
def cli_json(capsys, *argv):
    import json

    from scarapid import cli

    assert cli.main([*argv, "--json"]) == 0
    return json.loads(capsys.readouterr().out)


@pytest.mark.outside_core
def test_bounds_on_the_ngamsom_preset_are_the_paper_bounds_and_its_outer_bounds_the_tape(capsys):
    from scarapid.ngamsom import study

    got = cli_json(capsys, "bounds", "--preset", "ngamsom-case1", "--rigorous", "--tolerance", "1e-2")
    want = study.bounds_cmd(2.07, rigorous=True, tolerance=1e-2).data  # today's `ngamsom bounds --rigorous`
    assert got["window_s"] == [0.0, 2 * np.pi] and got["mp_range_kg"] == [0.0, 2.07]
    A_lo, A_hi = np.array(got["A_lower"]), np.array(got["A_upper"])
    scale = np.abs(want["A_nominal"]).max()
    np.testing.assert_allclose(A_lo[4:6, 3:6], want["A_nominal"], rtol=0, atol=1e-9 * scale)  # (the refinement's)
    np.testing.assert_allclose(A_hi[4:6, 3:6] - A_lo[4:6, 3:6], want["A_width"], rtol=0, atol=1e-9 * scale)
    np.testing.assert_allclose(np.array(got["B_upper"])[4:6] - np.array(got["B_lower"])[4:6], want["B_width"],
                               rtol=0, atol=1e-9 * np.abs(want["B_nominal"]).max())
    for k in ("A_lower_outer", "A_upper_outer", "B_lower_outer", "B_upper_outer"):  # identical numbers
        block = np.array(got[k])[4:6, 3:6] if k[0] == "A" else np.array(got[k])[4:6]
        assert block.tolist() == want[k], k
    assert got["max_gap"] == want["max_gap"] and got["cells"] == want["cells"]
    np.testing.assert_array_equal(np.array(got["A_lower_outer"])[0:4, 2:6], np.eye(4))


def test_bounds_refuse_rigorous_where_no_tape_is_generated(capsys):
    from scarapid import cli

    assert cli.main(["bounds", "--preset", "zhang", "--rigorous"]) == 2
    assert "the interval tape of the error dynamics of arm 'zhang'" in capsys.readouterr().err
    assert cli.main(["bounds", "--preset", "ngamsom-case1", "--rigorous", "--set",
                     "uncertainty.relative={m1=0.1}"]) == 2
    assert "is not generated yet" in capsys.readouterr().err
    assert cli.main(["bounds", "--preset", "zhang", "--tolerance", "1e-2"]) == 2
    assert "needs --rigorous" in capsys.readouterr().err


def test_design_map_on_the_ngamsom_preset_is_the_derived_z_grid(capsys, tmp_path):
    from scarapid.design import riccati as floor
    from scarapid.ngamsom import design

    got = cli_json(capsys, "design-map", "--preset", "ngamsom-case1", "--n", "12", "--out", str(tmp_path))
    rho, eta = np.linspace(0.1, 10.0, 12), np.linspace(1.0, 200.0, 12)
    assert got["rho"] == rho.tolist() and got["eta"] == eta.tolist()
    want = design.zgrid(rho, eta, data="derived")  # `ngamsom grid --data derived` on the same box
    np.testing.assert_allclose(got["max_eig"], want.max_eig, rtol=1e-9)
    assert got["certified_fraction"] == want.n_negative / want.max_eig.size
    best = got["best"]
    assert (best["rho"], best["eta"]) == want.argmin and np.isclose(best["max_eig"], want.minimum, rtol=1e-9)
    K = floor.design_point(design.box("derived"), best["rho"], best["eta"]).K
    np.testing.assert_allclose(best["K"], K, rtol=1e-9, atol=1e-12 * np.abs(K).max())
    assert sorted(p.name for p in tmp_path.iterdir()) == ["ngamsom-case1_design_map.json",
                                                          "ngamsom-case1_design_map.png"]


def test_design_map_refuses_bad_ranges_naming_the_flag(capsys):
    from scarapid import cli

    for argv, message in ((["--rho", "5", "1"], "--rho [5, 1] is empty"), (["--eta", "0.5", "2"], "--eta must be >= 1"),
                          (["--rho", "0", "1"], "--rho must be > 0"), (["--n", "0"], "--n")):
        assert cli.main(["design-map", "--preset", "zhang", *argv]) == 2
        assert message in capsys.readouterr().err


# ---- item 5: certificates of any scenario ---------------------------------------------------------------
ZHANG_ROBUST = {"payload_kg": [0.0, 4.0], "relative": {"m1": 0.1, "m2": 0.1}}


def test_the_drive_loops_error_form_without_a_drive_is_the_arms_error_linearization():
    from scarapid.robust.certificate import loop_form

    # J_m = 0, r = 1 and no drive damping: J_eff q_ddot + B_eff q_dot + d = u is the arm under the torque u
    sc = scarapid.load_scenario("zhang", {"controller.J_eff_kg_m2": None, "controller.J_eff_payload_kg": None,
                                          "controller.J_m_kg_m2": 0.0, "controller.gear_ratio": 1.0,
                                          "controller.motor_damping_Nm_s_rad": [0.0, 0.0]})
    form = loop_form(sc)
    assert form.kind == "drive_pid"
    np.testing.assert_array_equal(form.K, -np.hstack([np.diag([72.997, 31.917]), np.diag([9.003, 3.937]),
                                                      np.diag([0.302, 0.076])]))
    t, mp = np.linspace(0.0, 1.0, 11), np.linspace(0.0, 4.0, 11)
    for params in (None, {"m1": 9.5, "m2": 5.4}):
        lin = form.lin if params is None else form.lin.varied(params)
        A, B = lin(t, mp)
        A0, B0 = sc.error_linearization(t, payload_kg=mp, params=params)
        np.testing.assert_allclose(A, A0, rtol=0, atol=1e-12 * np.abs(A0).max())
        np.testing.assert_allclose(B, B0, rtol=0, atol=1e-12 * np.abs(B0).max())


def _drive_loops_by_differences(sc, t, mp, params, h=1e-6):
    """A - B K of the drive loop by central differences of the generated closed loop itself (gains included)."""
    from scarapid.kernels import evaluate, signature

    rhs, names = sc.plan.rhs, list(signature(sc.plan.rhs).params)
    ref = sc.reference_at(t)
    out = []
    for ti, mi, pi, qd, qdd in zip(t, mp, params, ref["q_d"], ref["q_d_dot"]):
        arm = sc.arm.with_params(**pi)
        p = sc.plan.p.copy()
        for n, v in arm.params.items():
            if n in names:
                p[names.index(n)] = v
        p[names.index("mp_mean")], p[names.index("mp_amp")] = mi, 0.0
        x0 = np.concatenate([qd, qdd, np.zeros(2)])
        J = np.zeros((6, 6))
        for k in range(6):
            d = np.zeros(6)
            d[k] = h
            f = [evaluate(rhs, [[ti]], [x0 + s * d], np.zeros((1, 2)), p[None])[0][0] for s in (1, -1)]
            J[:, k] = (f[0] - f[1]) / (2 * h)
        S = np.zeros((6, 6))
        S[0:2, 4:6], S[2:4, 0:2], S[4:6, 2:4] = np.eye(2), -np.eye(2), -np.eye(2)
        out.append(S @ J @ S.T)
    return np.array(out)


@pytest.mark.outside_core
@pytest.mark.slow
def test_certify_on_zhang_holds_for_the_preset_gains_and_fails_for_a_destabilising_one(capsys, rng):
    from scarapid.ngamsom.certify import decay_rate

    sc = scarapid.load_scenario("zhang", {"uncertainty": ZHANG_ROBUST})
    got = cli_json(capsys, "certify", "--preset", "zhang", "--set", "uncertainty.payload_kg=[0.0, 4.0]",
                   "--set", "uncertainty.relative={m1 = 0.1, m2 = 0.1}")
    assert got["controller"]["kind"] == "drive_pid" and got["box"] == "sampled"
    assert got["mp_range_kg"] == [0.0, 4.0] and got["param_ranges"] == {"m1": [9.0, 11.0], "m2": [4.5, 5.5]}
    lm = got["lmi"]
    assert lm["lmi_holds_on_dense_sample"] and lm["lmi_alpha_per_s"] > 1.0 and got["certified"]["lmi_sampled"]
    assert "floquet_skipped" in got and "not periodic" in got["floquet_skipped"]
    # the claim where the certificate never looked: 300 random points of the set, the loops differentiated
    # numerically from the generated closed loop (the drive, its gains and the arm)
    n = 300
    t, mp = rng.uniform(0.0, 1.0, n), rng.uniform(0.0, 4.0, n)
    params = [{"m1": rng.uniform(9.0, 11.0), "m2": rng.uniform(4.5, 5.5)} for _ in range(n)]
    loops = _drive_loops_by_differences(sc, t, mp, params)
    rates = decay_rate(np.array(lm["P"]), loops)
    assert rates.min() > 0.9 * lm["lmi_alpha_verified_per_s"]
    # a destabilising gain: K_P negated on both joints
    bad = cli_json(capsys, "certify", "--preset", "zhang", "--set", "uncertainty.payload_kg=[0.0, 4.0]",
                   "--set", "uncertainty.relative={m1 = 0.1, m2 = 0.1}", "--set", "controller.KP=[-9.003, -3.937]")
    assert bad["lmi"]["lmi_alpha_per_s"] is None and not bad["lmi"]["lmi_holds_on_dense_sample"]
    assert bad["lmi"]["status"] == "a sampled closed loop is unstable" and not bad["certified"]["lmi_sampled"]
    bad_sc = sc.with_({"controller.KP": [-9.003, -3.937]})
    unstable = _drive_loops_by_differences(bad_sc, t[:20], mp[:20], params[:20])
    assert np.linalg.eigvals(unstable).real.max() > 0  # independently: the frozen loops are unstable


@pytest.mark.outside_core
@pytest.mark.slow
def test_certify_continuum_on_the_ngamsom_preset_is_ngamsom_certify_digit_for_digit(capsys):
    got = cli_json(capsys, "certify", "--preset", "ngamsom-case1", "--continuum", "--rate-tol", "0.02")
    want = cli_json(capsys, "ngamsom", "certify", "--continuum", "--gain", "printed", "--rate-tol", "0.02")
    assert got["box"] == "guaranteed"
    c, w = dict(got["continuum"]), dict(want["continuum"])
    assert w.pop("gain") == "printed" and c["K"] == w["K"]
    assert c == w  # certified, decay_rate, cells, verification, failing_cell: the same numbers
    assert set(c) >= {"certified", "decay_rate", "cells", "verification", "failing_cell"}


@pytest.mark.outside_core
def test_certify_floquet_on_the_ngamsom_preset_is_the_generated_monodromy(capsys):
    from scarapid.ngamsom import certify, paper

    got = cli_json(capsys, "certify", "--preset", "ngamsom-case1", "--no-lmi")
    want = certify.floquet(paper.K, k_mp=1.035)  # the generated variational equations, dopri5
    assert got["floquet"]["period_s"] == 2 * np.pi
    np.testing.assert_allclose(got["floquet"]["multipliers_abs"][:4], want["multipliers_abs"][:4], rtol=1e-8)
    assert got["floquet"]["stable"] and "lmi_skipped" in got
    from scarapid.ngamsom.bounds import outer_box

    bx = outer_box(2.07)  # the guaranteed box: its frozen corners as `ngamsom certify --box outer` has them
    assert got["frozen_corners"] == certify.frozen_corners(bx, paper.K)


@pytest.mark.parametrize(
    ("argv", "message"),
    [
        (["examples/sliding_mode_on_zhang_move.toml"], "kind = 'smc': no certificate: sliding mode switches"),
        (["examples/computed_torque_on_zhang_move.toml"], "kind = 'ctc': no certificate: computed torque"),
        (["examples/digital_pid_on_zhang_move.toml"], "sample_time_s: the certificates are of the continuous loop"),
        (["--preset", "zhang", "--continuum"], "--continuum: the interval tape of the error dynamics of the "
                                               "'drive_pid' loop is not generated yet"),
        (["--preset", "zhang", "--set", "controller.formulation='II'"], "formulation = 'II'"),
        (["--preset", "ngamsom-case1", "--continuum", "--set", "uncertainty.relative={m1 = 0.1}"],
         "--continuum: the interval tape of the error dynamics of arm 'ngamsom'.* is not generated yet"),
        (["--preset", "ngamsom-case1", "--rate-tol", "0.1"], "needs --continuum"),
    ],
)
def test_certify_refuses_what_it_cannot_certify_saying_why(capsys, argv, message):
    import re

    from scarapid import cli

    assert cli.main(["certify", *argv]) == 2
    assert re.search(message, capsys.readouterr().err)


# ---- item 6: design = "robust" -----------------------------------------------------------------------------
def _zhang_design_sample(sc):
    """A - B K's (A, B) on the robust search's design grid, built from Scenario.error_linearization alone."""
    import itertools

    T, M = np.meshgrid(np.linspace(0.0, 1.0, 16), np.linspace(0.0, 4.0, 3), indexing="ij")
    A, B = [], []
    for m1, m2 in itertools.product((9.0, 11.0), (4.5, 5.5)):
        a, b = sc.error_linearization(T.ravel(), payload_kg=M.ravel(), params={"m1": m1, "m2": m2})
        A.append(a)
        B.append(b)
    return np.concatenate(A), np.concatenate(B)


@pytest.mark.outside_core
@pytest.mark.slow
def test_the_robust_design_is_certified_and_no_grid_point_has_a_larger_certified_rate(capsys, rng):
    from scarapid.design.robust import ROBUST_BISECTIONS
    from scarapid.ngamsom.certify import decay_rate, max_decay_lyapunov

    sc = scarapid.load_scenario("zhang", {"controller": {"kind": "pid", "design": "robust", "search_n": 3},
                                          "uncertainty": ZHANG_ROBUST})
    r = sc.controller.robust_of(sc)
    d = r.to_dict()
    assert sc.controller.gain(sc).tobytes() == r.design.K.tobytes()  # the run's gain is the design's
    assert d["certificate"]["holds"] and d["certificate"]["decay_rate_per_s"] == r.decay_rate > 0
    assert d["search"]["rho_range"] == [0.1, 1e4] and d["search"]["eta_range"] == [1.0, 200.0]
    # the certificate recomputed: its P on 2000 random points of the set, from the scenario's own linearisation
    n, groups = 2000, 20
    t, mp = rng.uniform(0.0, 1.0, n), rng.uniform(0.0, 4.0, n)
    loops = []
    for g in range(groups):
        params = {"m1": rng.uniform(9.0, 11.0), "m2": rng.uniform(4.5, 5.5)}
        sel = slice(g * n // groups, (g + 1) * n // groups)
        A, B = sc.error_linearization(t[sel], payload_kg=mp[sel], params=params)
        loops.append(A - B @ r.design.K)
    assert decay_rate(r.P, np.concatenate(loops)).min() > 0.9 * r.verified_rate > 0
    # and by `scarapid certify`'s computation (its own SDP, 12 bisections)
    from scarapid.robust.certificate import certify_cmd

    got = certify_cmd(sc).data
    assert got["lmi"]["lmi_holds_on_dense_sample"] and got["lmi"]["lmi_alpha_per_s"] > 0.99 * r.decay_rate
    # no grid point beats it: a point's rate is at most its slowest sampled frozen eigenvalue (Re lambda <= -alpha
    # wherever A'P + PA + 2 alpha P <= 0), so the LMI is solved wherever that bound exceeds the design's rate
    A, B = _zhang_design_sample(sc)
    for rho in d["search"]["rho_grid"]:
        for eta in d["search"]["eta_grid"]:
            K = scarapid.load_scenario("zhang", {"controller": {"kind": "pid", "design": "riccati", "rho": rho,
                                                                "eta": eta}, "uncertainty": ZHANG_ROBUST})
            K = K.controller.gain(K)
            Acl = A - B @ K
            bound = -np.linalg.eigvals(Acl).real.max()
            if bound > r.decay_rate:
                alpha, _, _ = max_decay_lyapunov(Acl, bisections=ROBUST_BISECTIONS)
                assert alpha is None or alpha <= r.decay_rate * (1 + 1e-12), (rho, eta, alpha)
    assert len(d["search"]["points"]) >= 9


@pytest.mark.parametrize(
    ("controller", "message"),
    [
        ({"design": "robust", "rho": 3.0}, r"design = 'robust' searches rho and eta: give rho_range"),
        ({"design": "robust", "rho_range": [5.0, 1.0]}, r"rho_range = \[5, 1\] is empty"),
        ({"design": "robust", "rho_range": [0.0, 1.0]}, r"rho_range must be > 0"),
        ({"design": "robust", "eta_range": [0.5, 2.0]}, r"eta_range must be >= 1"),
        ({"design": "robust", "search_n": 0}, r"search_n must be >= 1"),
        ({"design": "riccati", "rho": 3.0, "eta": 90.0, "rho_range": [1.0, 2.0]}, r"need design = 'robust'"),
    ],
)
def test_bad_robust_designs_are_refused_naming_the_key(controller, message):
    with pytest.raises(ParameterError, match=message):
        scarapid.load_scenario("zhang", {"controller": {"kind": "pid", **controller}})


@pytest.mark.slow
def test_a_run_reports_the_robust_design_and_its_certificate(capsys):
    got = cli_json(capsys, "run", "--preset", "ngamsom-case1", "--set", "controller.K=", "--set",
                   "controller.design='robust'", "--set", "controller.search_n=2", "--set", "simulation.t_end=1.0")
    design = got["controller"]["design"]
    assert design["certificate"]["holds"] and design["certificate"]["decay_rate_per_s"] > 0
    K = np.array(design["K"])
    used = got["controller"]["params"]
    assert [[used[f"K{i + 1}{j + 1}"]["value"] for j in range(6)] for i in range(2)] == K.tolist()
    assert {p["rho"] for p in design["search"]["points"]} >= {0.1, 1e4}
