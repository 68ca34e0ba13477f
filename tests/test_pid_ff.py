"""``[controller] kind = "pid_ff"``: the PID with model feed-forward, T_c = T_ff - K (int e, e, e_dot).

The kind is not shipped (``shipped = False``): its closed loops are derived and compiled when first
needed, one family per arm and reference, into the session's ``SCARAPID_CACHE``
(``scarapid.scenario.loops``). The numerical checks run them through ``simulate_batch`` with the parameter vector the
scenario itself packs (``Scenario.params``) on the grid of the same scenario with ``kind = "pid"``
(same reference, breakpoints, samples and options). Every expected value is computed another way:
the arm's own M, h and g from ``scarapid.model``, SciPy's ``solve_ivp`` on the law written in
Python, the equilibrium of the PD law solved by root finding. The scenario-level checks (``run``,
``run_batch``, a sweep chunk, the sampling study) resolve the loop as a user does.
"""

from __future__ import annotations

import math
import pickle
from dataclasses import replace

import numpy as np
import pytest
from scipy.integrate import solve_ivp
from scipy.optimize import fsolve

import scarapid
from scarapid.errors import ParameterError
from scarapid.kernels import evaluate, pack_params, signature
from scarapid.scenario import loops
from scarapid.scenario.format import section_from_table
from scarapid.simulate import simulate_batch

pytestmark = [pytest.mark.slow, pytest.mark.codegen]

REFERENCES = ("lspb", "sinusoid")
#: the integration of the continuous runs (the error of exact tracking is the integrator's alone)
RTOL, ATOL = 1e-10, 1e-12
ACCURATE = {"method": "dopri5", "rtol": RTOL, "atol": ATOL}


@pytest.fixture(scope="module")
def family():
    """{(arm, reference): the C prefix of its pid_ff family}, as a scenario resolves it (built on demand into
    the session's cache, once for every test that needs it)."""
    out = {}
    for arm in ("zhang", "ngamsom"):
        for ref in REFERENCES:
            rhs = loops.closed_loop((arm, ref, "pid_ff", None, False))
            out[arm, ref] = rhs.removesuffix(f"_{ref}_pid_ff_rhs")
    return out


# ---- scenarios ----------------------------------------------------------------------------------------
#: Zhang's preset with a joint-torque PID placed by Eq. 29 (the pole of bench/quick.py's digital PID)
ZHANG_PID = {"kind": "pid", "design": "pole_placement", "p_per_s": [40.0, 40.0], "zeta": [0.9, 0.9],
             "omega_n_rad_s": [40.0, 40.0]}


def zhang(ref: str = "lspb", **sections) -> scarapid.Scenario:
    """Zhang's arm and LSPB move (2 kg at the tip) under ZHANG_PID, integrated accurately; or a joint sinusoid."""
    doc = {"controller": ZHANG_PID,
           "simulation": {**ACCURATE, "t_end": 1.5 if ref == "lspb" else 2.0, "output_dt": 1e-3}}
    if ref == "sinusoid":
        doc["reference"] = {"kind": "sinusoid", "amplitude_rad": [0.6, 0.8], "frequency_rad_s": [3.0, 4.0],
                            "offset_rad": [0.3, 1.4], "phase_rad": [0.0, 1.0]}
    doc.update(sections)
    return scarapid.load_scenario("zhang").with_(doc)


def ngamsom(ref: str = "sinusoid", **sections) -> scarapid.Scenario:
    """Ngamsom's arm with its time-varying payload m_p(t) = 1.035 (1 + sin t) kg, no disturbance, a placed PID."""
    motion = ({"kind": "sinusoid", "amplitude_rad": [1.0, 1.0], "frequency_rad_s": [1.0, 1.0],
               "phase_rad": [0.0, math.pi / 2]} if ref == "sinusoid" else
              {"kind": "lspb", "start_m": [0.40, 0.20], "end_m": [0.10, 0.45], "t_f_s": 1.0, "t_b_s": 0.3})
    doc = {"arm": {"model": "ngamsom"}, "reference": motion,
           "controller": {"kind": "pid", "design": "pole_placement", "p_per_s": [30.0, 30.0], "zeta": [0.9, 0.9],
                          "omega_n_rad_s": [20.0, 20.0]},
           "payload": {"kind": "sinusoid", "mean_kg": 1.035, "amplitude_kg": 1.035, "frequency_rad_s": 1.0},
           "simulation": {**ACCURATE, "t_end": 3.0 if ref == "sinusoid" else 1.5, "output_dt": 1e-3}}
    doc.update(sections)
    return scarapid.load_scenario(doc)


def as_ff(sc: scarapid.Scenario, **keys) -> scarapid.Scenario:
    """The scenario with its PID's keys under ``kind = "pid_ff"`` plus ``keys`` (its loop not looked for)."""
    table = {**sc.to_mapping()["controller"], "kind": "pid_ff", **keys}
    return replace(sc, controller=section_from_table("controller", table))


def direct(family, ff: scarapid.Scenario, grid: scarapid.Scenario):
    """Run ``ff``'s pid_ff loop from the family on ``grid``'s plan (the same scenario with kind = "pid").

    Returns (t, e (n, 2) rad, tau (n, 2) N*m, accepted steps)."""
    pl = grid.plan
    digital = grid.digital
    arm = grid.arm.name
    ref = grid.reference.generated_reference
    stem = f"{family[arm, ref]}_{ref}_pid_ff{'_digital' if digital else ''}"
    rhs = f"{stem}_rhs"
    p = pack_params(signature(rhs), ff.params())
    res = simulate_batch(rhs, pl.timepts, pl.x0, p[None], u=pl.u, breakpoints=pl.breaks, options=pl.options,
                         jump=f"{stem}_jump" if digital else None)
    assert res.ok.all(), res.failures
    x = res.x[0]
    u = np.zeros((1, 5 if digital else 2))
    out = dict(zip([o for o, _ in signature(f"{stem}_outputs").outputs],
                   evaluate(f"{stem}_outputs", res.t.reshape(-1, 1), x, u, p[None])))
    return res.t, out["q_ref"] - out["q"], out["tau"], int(res.stats[0][1])


# ---- the loops are derived on demand ------------------------------------------------------------------
def test_the_kind_is_not_shipped():
    from codegen.models.closed_loop import shipped_loops
    from codegen.models.controllers import CONTROLLERS

    assert CONTROLLERS["pid_ff"].shipped is False
    assert not [pair for pair in shipped_loops() if pair[1] == "pid_ff"]
    shipped = [n for m in scarapid.manifest()["models"].values() for n in m["functions"]]
    assert "zhang_lspb_pid_digital_step" in shipped and not [n for n in shipped if "pid_ff" in n]


# ---- the law ------------------------------------------------------------------------------------------
def _reference(arm: str, ref: str, t: np.ndarray, prm: dict) -> dict[str, np.ndarray]:
    """q_d, q_d_dot, q_d_ddot of the shipped reference function (the loop's own reference, generated apart)."""
    name = f"{arm}_{ref}_reference"
    out = evaluate(name, t.reshape(-1, 1), pack_params(signature(name), {n: prm[n] for n in signature(name).params}))
    return dict(zip([o for o, _ in signature(name).outputs], out))


def _arm_at(sc: scarapid.Scenario, prm: dict, m_p: float) -> scarapid.Arm:
    """The scenario's arm with tip mass m_p, I_p by the scenario's payload law."""
    return sc.arm.with_params(m_p=m_p, I_p=prm["Ip_offset"] + prm["Ip_factor"] * m_p)


@pytest.mark.parametrize("arm,ref", [("zhang", "lspb"), ("zhang", "sinusoid"), ("ngamsom", "lspb"),
                                     ("ngamsom", "sinusoid")])
def test_the_torque_is_the_model_feedforward_minus_K_x(family, arm, ref, rng):
    """At 200 random points: tau = M_hat(q_d) q_d_ddot + h_hat(q_d, q_d_dot) - K x (inverse dynamics) or
    g_hat(q_d) - K x (gravity), plus K_v q_d_dot + K_a q_d_ddot, with M, h, g of scarapid.model at the
    estimated payload (the plant's m_p(t), or mp_hat); to 1e-12 of the torque's size."""
    sc = as_ff(zhang(ref) if arm == "zhang" else ngamsom(ref))
    name = f"{family[arm, ref]}_{ref}_pid_ff_outputs"
    base = sc.params()
    n = 200
    t = rng.uniform(-0.1, 2.0, n)
    x = rng.normal(0.0, 0.05, (n, 6))
    rows, want = [], []
    refs = _reference(arm, ref, t, base)
    for i in range(n):
        prm = dict(base)
        prm.update({f"K{a}{b}": rng.normal(0.0, 200.0) for a in (1, 2) for b in range(1, 7)})
        prm.update(est_exact=float(rng.integers(2)), mp_hat=rng.uniform(0.0, 4.0), ff_id=float(rng.integers(2)))
        prm.update({f"{g}{k}": rng.normal(0.0, 2.0) for g in ("kvff", "kaff") for k in (1, 2)})
        rows.append(pack_params(signature(name), prm))
        mp = prm["mp_mean"] + prm["mp_amp"] * math.sin(prm["mp_w"] * t[i] + prm["mp_phi"])
        est = _arm_at(sc, prm, prm["est_exact"] * mp + (1 - prm["est_exact"]) * prm["mp_hat"])
        q, qd, qdd = refs["q_d"][i], refs["q_d_dot"][i], refs["q_d_ddot"][i]
        ff = (est.mass_matrix(q) @ qdd + est.bias(q, qd)) if prm["ff_id"] else est.gravity(q)
        kv, ka = (np.array([prm[g + "1"], prm[g + "2"]]) for g in ("kvff", "kaff"))
        K = np.array([prm[f"K{a}{b}"] for a in (1, 2) for b in range(1, 7)]).reshape(2, 6)
        want.append(ff + kv * qd + ka * qdd - K @ x[i])
    out = evaluate(name, t.reshape(-1, 1), x, np.zeros((1, 2)), np.array(rows))
    tau = out[[o for o, _ in signature(name).outputs].index("tau")]
    want = np.array(want)
    np.testing.assert_allclose(tau, want, rtol=0, atol=1e-12 * np.max(np.abs(want)))
    assert np.max(np.abs(want)) > 1.0  # (a torque to compare: N*m)


def test_the_digital_step_holds_the_feedforward_of_the_sample_instant(family, rng):
    """One sample of the digital pid_ff (backward Euler, no filter, no delay) at 200 random points equals
    the discrete PID written here: e = q_d(t_k) - y, v = (y - y_prev) / T_s, int e += T_s e, and
    tau = T_ff(t_k) - K (int e, e, q_d_dot(t_k) - v), T_ff of the reference at the sample instant."""
    sc = as_ff(zhang(controller={**ZHANG_PID, "sample_time_s": 1e-3}), estimate="exact")  # backward Euler
    base = sc.params()
    assert (base["disc"], base["Tf"], base["delay"], base["aw_mode"], base["tau_lim1"]) == (1.0, 0.0, 0.0, 0.0, 0.0)
    name = f"{family['zhang', 'lspb']}_lspb_pid_ff_digital_step"
    n = 200
    t = rng.uniform(0.0, 1.2, n)
    refs = _reference("zhang", "lspb", t, base)
    rows, y, m, want_tau, want_m = [], [], [], [], []
    for i in range(n):
        prm = dict(base)
        prm.update({f"K{a}{b}": rng.normal(0.0, 200.0) for a in (1, 2) for b in range(1, 7)})
        prm.update(Ts=rng.uniform(1e-4, 1e-2), ff_id=float(rng.integers(2)))
        rows.append(pack_params(signature(name), prm))
        q, qd, qdd = refs["q_d"][i], refs["q_d_dot"][i], refs["q_d_ddot"][i]
        yi = q + rng.normal(0.0, 0.01, 2)
        mi = rng.normal(0.0, 0.1, 12)
        mi[4:6] = yi - prm["Ts"] * (qd + rng.normal(0.0, 0.1, 2))  # a last measurement one sample back
        est = _arm_at(sc, prm, prm["mp_mean"])
        ff = (est.mass_matrix(q) @ qdd + est.bias(q, qd)) if prm["ff_id"] else est.gravity(q)
        e = q - yi
        v = (yi - mi[4:6]) / prm["Ts"]
        xi = mi[2:4] + prm["Ts"] * e
        K = np.array([prm[f"K{a}{b}"] for a in (1, 2) for b in range(1, 7)]).reshape(2, 6)
        tau = ff - K @ np.concatenate([xi, e, qd - v])
        y.append(yi), m.append(mi), want_tau.append(tau)
        want_m.append(np.concatenate([tau, xi, yi, v, e, np.zeros(2)]))
    tau, m_next = evaluate(name, t.reshape(-1, 1), np.array(y), np.array(m), np.array(rows))
    want_tau, want_m = np.array(want_tau), np.array(want_m)
    np.testing.assert_allclose(tau, want_tau, rtol=0, atol=1e-12 * np.max(np.abs(want_tau)))
    np.testing.assert_allclose(m_next, want_m, rtol=1e-12, atol=1e-12 * np.max(np.abs(want_m)))


# ---- tracking --------------------------------------------------------------------------------------------
CASES = {("zhang", "lspb"): lambda: zhang("lspb"), ("zhang", "sinusoid"): lambda: zhang("sinusoid"),
         ("ngamsom", "lspb"): lambda: ngamsom("lspb"), ("ngamsom", "sinusoid"): lambda: ngamsom("sinusoid")}


@pytest.mark.parametrize("case", list(CASES), ids=lambda c: "-".join(c))
def test_exact_inverse_dynamics_tracks_to_the_integrators_tolerance(family, case):
    """From zero error, T_ff = M(q_d) q_d_ddot + h(q_d, q_d_dot) with the plant's own payload (Ngamsom's
    varies in time) makes e = 0 an exact solution of the closed loop: M(q_d) q_ddot = M(q_d) q_d_ddot at
    e = 0. What is left is the integrator's error: at most sqrt(6) atol per accepted step (its RMS error
    norm scaled by atol where the state is 0), carried by stable error dynamics, so max |e| is held below
    (accepted steps) * sqrt(6) * atol. The same gains without the feed-forward leave errors a thousand
    times that bound and more."""
    pid = CASES[case]()
    ff = as_ff(pid, feedforward="inverse_dynamics", estimate="exact")
    t, e, tau, steps = direct(family, ff, pid)
    bound = steps * math.sqrt(6) * ATOL
    assert np.max(np.abs(e)) <= bound, (np.max(np.abs(e)), bound)
    plain = pid.run()
    assert np.max(np.abs(plain.e)) > 1e3 * bound
    assert np.all(np.isfinite(tau)) and np.max(np.abs(tau)) > 0.1  # the feed-forward carries the motion (N*m)


def _lspb(sc: scarapid.Scenario):
    """The LSPB joint motion written here: the path profile of SPEC section 4 and the arm's inverse kinematics."""
    r = sc.reference
    po, pf = np.array(r.start_m), np.array(r.end_m)
    tf, tb = r.t_f_s, r.t_b_s
    v = 1.0 / (tf - tb)
    a = v / tb
    arm = sc.arm

    def motion(t: float):
        if t < tb:
            s, sd, sdd = 0.5 * a * t**2, a * t, a
        elif t < tf - tb:
            s, sd, sdd = v * (t - 0.5 * tb), v, 0.0
        elif t <= tf:
            s, sd, sdd = 1 - 0.5 * a * (tf - t) ** 2, a * (tf - t), -a
        else:
            s, sd, sdd = 1.0, 0.0, 0.0
        d = pf - po
        q = arm.ik(po + s * d, r.branch)
        qd = arm.ik_vel(q, sd * d)
        return q, qd, arm.ik_acc(q, qd, sdd * d)

    return motion, [tb, tf - tb, tf]


def _sinusoid(sc: scarapid.Scenario):
    r = sc.reference
    amp, w, off, phi = (np.array(v) for v in (r.amplitude_rad, r.frequency_rad_s, r.offset_rad, r.phase_rad))

    def motion(t: float):
        arg = w * t + phi
        return off + amp * np.sin(arg), amp * w * np.cos(arg), -amp * w * w * np.sin(arg)

    return motion, []


@pytest.mark.parametrize("case", [("zhang", "lspb"), ("ngamsom", "sinusoid")], ids=lambda c: "-".join(c))
def test_a_nominal_model_leaves_what_the_pid_leaves(family, case):
    """estimate = "nominal": the internal model has no payload (Zhang's 2 kg; Ngamsom's 0 to 2.07 kg in
    time). The error is the PID's answer to the payload the feed-forward misses: the same law written in
    Python (T_ff from scarapid.model's M and h without payload, the plant with it, SciPy's DOP853 at
    rtol 1e-12) gives the same joint angles to 1e-6 rad, and that error is far from the exact model's."""
    pid = CASES[case]()
    ff = as_ff(pid, feedforward="inverse_dynamics", estimate="nominal")
    t, e, _, _ = direct(family, ff, pid)
    prm = ff.params()
    K = ff.controller.gain(ff)
    nominal = _arm_at(ff, prm, 0.0)
    motion, kinks = (_lspb if case[1] == "lspb" else _sinusoid)(ff)

    def rhs(s, y):
        q, qd, z = y[0:2], y[2:4], y[4:6]
        q_d, qd_d, qdd_d = motion(s)
        tau = nominal.mass_matrix(q_d) @ qdd_d + nominal.bias(q_d, qd_d) - K @ np.concatenate([z, q_d - q, qd_d - qd])
        plant = _arm_at(ff, prm, prm["mp_mean"] + prm["mp_amp"] * math.sin(prm["mp_w"] * s + prm["mp_phi"]))
        return np.concatenate([qd, plant.forward_dynamics(q, qd, tau), q_d - q])

    q0, qd0, _ = motion(0.0)
    y = np.concatenate([q0, qd0, np.zeros(2)])
    edges = [0.0, *[k for k in kinks if k < t[-1]], t[-1]]  # restarted at the reference's kinks
    q_py = np.empty((t.size, 2))
    for lo, hi in zip(edges[:-1], edges[1:]):
        inside = (t >= lo) & (t <= hi)
        at = np.union1d(t[inside], [hi])
        sol = solve_ivp(rhs, (lo, hi), y, method="DOP853", rtol=1e-12, atol=1e-12, t_eval=at)
        assert sol.success, sol.message
        q_py[inside] = sol.y[0:2, np.isin(at, t[inside])].T
        y = sol.y[:, -1]
    e_py = np.array([motion(s)[0] for s in t]) - q_py
    np.testing.assert_allclose(e, e_py, rtol=0, atol=1e-6)
    _, exact, _, _ = direct(family, as_ff(pid, estimate="exact"), pid)
    assert np.max(np.abs(e)) > 1e4 * np.max(np.abs(exact))  # the payload the model misses shows


def test_gravity_feedforward_holds_a_pose_without_integral_action(family):
    """Zhang's ``paper`` convention (in-plane gravity 9.81 m/s^2), a pose held from a 0.05 rad error with
    K_I = 0. Plain PD settles where K_P e = g(q_d - e): e of the size g / K_P, found here by root finding
    on scarapid.model's gravity. With feedforward = "gravity" the PD's equilibrium is e = 0 and the error
    decays to it: below 1e-9 rad after 3 s (the slowest pole of the loop linearised there is near
    -11 1/s: e^-33 of the start)."""
    pd = zhang(arm={"model": "zhang", "convention": "paper", "m1": 10.0, "m2": 5.0},
               reference={"kind": "hold", "q_rad": [0.3, 1.4]},
               controller={"kind": "pid", "KP": [400.0, 200.0], "KI": [0.0, 0.0], "KD": [40.0, 20.0]},
               initial={"error_rad": [0.05, -0.05]},
               simulation={**ACCURATE, "t_end": 3.0, "output_dt": 1e-3})
    assert pd.arm.params["g_plane"] == 9.81
    res = pd.run()
    q_d = np.array([0.3, 1.4])
    arm = _arm_at(pd, pd.params(), pd.params()["mp_mean"])
    KP = np.array([400.0, 200.0])
    e_star = fsolve(lambda e: KP * e - arm.gravity(q_d - e), arm.gravity(q_d) / KP, xtol=1e-14)
    assert np.max(np.abs(e_star)) > 0.02  # rad: g / K_P-sized
    np.testing.assert_allclose(res.e[-1], e_star, rtol=0, atol=1e-9)
    ff = as_ff(pd, feedforward="gravity", estimate="exact")
    _, e, tau, _ = direct(family, ff, pd)
    assert np.max(np.abs(e[-1])) < 1e-9
    np.testing.assert_allclose(tau[-1], arm.gravity(q_d), rtol=1e-9)  # holding on the feed-forward alone


def test_digital_feedforward_is_first_order_in_the_sample_time(family):
    """The digital pid_ff holds T_ff(t_k) over each sample: its tracking error on Zhang's move shrinks
    with T_s at first order (halving T_s halves it, within 25 %: a held torque lags T_ff by T_s / 2 on
    average), and at 1 ms it is a fifth of the digital PID's alone or less (measured: a ninth)."""
    errs = {}
    for Ts in (2e-3, 1e-3, 5e-4):
        pid = zhang(controller={**ZHANG_PID, "sample_time_s": Ts})
        ff = as_ff(pid, estimate="exact")
        _, e, _, _ = direct(family, ff, pid)
        errs[Ts] = np.max(np.abs(e))
        if Ts == 1e-3:
            plain = np.max(np.abs(pid.run().e))
    assert 1.5 < errs[2e-3] / errs[1e-3] < 2.5 and 1.5 < errs[1e-3] / errs[5e-4] < 2.5, errs
    assert errs[1e-3] < plain / 5, (errs, plain)


# ---- the scenario -------------------------------------------------------------------------------------------
def test_the_scenario_packs_the_pid_gains_and_the_feedforward():
    pid = zhang()
    ff = as_ff(pid, feedforward="gravity", estimate="constant", payload_estimate_kg=1.5,
               velocity_ff_Nm_s_rad=[0.5, 0.25], acceleration_ff_Nm_s2_rad=[0.1, 0.05])
    p, q = pid.params(), ff.params()
    assert {k: q[k] for k in p} == p  # the PID's design, bit for bit
    assert {k: q[k] for k in set(q) - set(p)} == {
        "est_exact": 0.0, "mp_hat": 1.5, "ff_id": 0.0, "kvff1": 0.5, "kvff2": 0.25, "kaff1": 0.1, "kaff2": 0.05}
    assert as_ff(pid, estimate="exact").params()["ff_id"] == 1.0  # inverse dynamics by default
    assert as_ff(pid).controller.estimate == "mean"  # as ctc's


@pytest.mark.parametrize("change,message", [
    ({"feedforward": "inverse"}, r"\[controller\] feedforward must be one of \('inverse_dynamics', 'gravity'\)"),
    ({"estimate": "perfect"}, r"\[controller\] estimate must be one of"),
    ({"estimate": "constant"}, r"estimate = 'constant' needs payload_estimate_kg"),
    ({"payload_estimate_kg": 1.0}, r"payload_estimate_kg applies to estimate = 'constant', not 'mean'"),
    ({"payload_estimate_kg": -1.0, "estimate": "constant"}, r"payload_estimate_kg must be >= 0"),
    ({"velocity_ff_Nm_s_rad": [1.0]}, r"velocity_ff_Nm_s_rad: 1 value\(s\) given; the arm has 2 joints"),
    ({"acceleration_ff_Nm_s2_rad": [1.0, float("nan")]}, r"acceleration_ff_Nm_s2_rad"),
    ({"feed_forward": "gravity"}, r"unknown key 'feed_forward'"),
    ({"KI": None}, r"\(kind = 'pid_ff'\) needs all of KP, KI and KD"),
    ({"KP": None, "KI": None, "KD": None}, r"\(kind = 'pid_ff'\) needs exactly one of K, KP/KI/KD or design"),
])
def test_bad_input_is_refused_naming_the_key(change, message):
    doc = scarapid.load_scenario("zhang").to_mapping()
    table = {"kind": "pid_ff", "KP": [400.0, 200.0], "KI": [100.0, 50.0], "KD": [40.0, 20.0], **change}
    doc["controller"] = {k: v for k, v in table.items() if v is not None}
    with pytest.raises(ParameterError, match=message):
        scarapid.load_scenario(doc)


def test_a_scenario_runs_its_pid_ff_loop(family):
    """Scenario.run of a pid_ff scenario is the loop run directly (continuous and digital)."""
    for pid in (zhang(), zhang(controller={**ZHANG_PID, "sample_time_s": 1e-3})):
        ff_doc = {**pid.to_mapping()["controller"], "kind": "pid_ff", "estimate": "nominal"}
        sc = pid.with_(controller=ff_doc)
        res = sc.run()
        _, e, tau, _ = direct(family, as_ff(pid, estimate="nominal"), pid)
        np.testing.assert_allclose(res.e, e, rtol=0, atol=1e-12)
        np.testing.assert_allclose(res.tau, tau, rtol=0, atol=1e-9)
        assert res.metrics["requirement_met"] is not None
        again = scarapid.Scenario.from_mapping(sc.to_mapping())
        assert again.controller == sc.controller and again.rhs == sc.rhs
        assert pickle.loads(pickle.dumps(sc)).controller == sc.controller


def test_limits_friction_and_sensor_apply_to_pid_ff():
    """A digital pid_ff with a torque limit and clamp anti-windup, friction, an encoder and noise: the torque
    stays within its limit, which holds over part of the move, and the limit and the friction the
    feed-forward does not model show as error ten times that of the loop without them."""
    doc = {"controller": {**ZHANG_PID, "kind": "pid_ff", "estimate": "exact", "sample_time_s": 1e-3},
           "actuator": {"torque_limit_Nm": [8.0, 1.2], "anti_windup": "clamp"},
           "friction": {"coulomb_Nm": [0.5, 0.2]},
           "sensor": {"encoder_counts_per_rev": [2**16, 2**16], "noise_std_rad": 1e-5}}
    sc = zhang(**doc)
    res = sc.run()
    assert np.all(np.abs(res.tau) <= np.array([8.0, 1.2]) + 1e-12)
    assert max(res.metrics["saturated_fraction"]) > 0
    free = zhang(controller=doc["controller"]).run()
    assert np.max(np.abs(res.e)) > 10 * np.max(np.abs(free.e))


def test_run_batch_and_a_sweep_chunk_run_pid_ff():
    """run_batch over the payload (the exact estimate follows each run's own) and a sweep chunk over the
    estimate: each run as Scenario.run gives it."""
    import json

    from scarapid.sweeps.layout import layout
    from scarapid.sweeps.runner import _probe, run_chunk

    ff = {**ZHANG_PID, "kind": "pid_ff", "estimate": "exact"}
    base = zhang(controller=ff)
    batch = scarapid.run_batch(base, {"payload.mass_kg": [0.0, 2.0, 4.0]})
    assert batch.ok.all()
    for i, m in enumerate((0.0, 2.0, 4.0)):
        assert batch[i].metrics == base.with_({"payload.mass_kg": m}).run().metrics
        assert max(batch[i].metrics["max_abs_e_rad"]) < 1e-9
    from scarapid.sweeps import read_spec

    spec = read_spec({"scenario": "zhang", "set": {f"controller.{k}": v for k, v in ff.items() if k != "estimate"}
                      | {"simulation.method": "dopri5", "simulation.rtol": RTOL, "simulation.atol": ATOL},
                      "axis": [{"key": "controller.estimate", "values": ["exact", "nominal"]}]})
    rows = spec.rows(0, spec.n_runs)
    table, _ = run_chunk(json.dumps(spec.base.to_mapping(), sort_keys=True), 0, rows, layout(spec, _probe(spec)), 1,
                         loops.code_digest(spec.base.plan.rhs))  # the digest a sweep sends: the family's key with it
    want = scarapid.run_batch(spec.base, rows)
    assert table.column("e_tf_mm").to_pylist() == [r.metrics["e_tf_mm"] for r in want]
    assert table.column("e_tf_mm").to_pylist()[0] < 1e-6 < table.column("e_tf_mm").to_pylist()[1]


def test_the_sampling_study_takes_pid_ff():
    from scarapid.studies import sampling_study

    sc = zhang(controller={**ZHANG_PID, "kind": "pid_ff", "estimate": "exact"})
    st = sampling_study(sc, sample_times_s=[5e-4, 1e-3, 2e-3], delays=[0], torque_fractions=[1.0, 0.5],
                        anti_windup=["clamp"], refine=False, back_calculation_gain="tracking")
    assert max(st.continuous["max_abs_e_rad"]) < 1e-9
    dev = st.deviation_rad[0]
    assert np.all(np.diff(dev) > 0)  # the sampled loop departs from the continuous one as T_s grows
    assert len(st.by_torque_limit["clamp"]) == 2 and st.n_runs >= 6
