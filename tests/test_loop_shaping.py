"""``design = "loop_shaping"``: per joint, the PID whose loop crosses 0 dB at a given frequency with a given margin.

Independent facts used: python-control's ``margin`` of the loop built here with python-control from
the arm's own mass matrix at the reference's start pose and its joint damping (1 / (M_kk s^2 + C_k s),
its zero-order-hold ``sample_system`` for a digital controller) and the PID the scenario runs (its
2 x 6 gain), digitised by ``sample_system`` of K_P + K_I / s + K_D s / (T_f s + 1) with the controller's
method and z^-1 for a one-sample delay; the crossover by root finding (brentq) of |L| = 1 on that loop;
the phase margins a PID reaches, in closed form for the continuous loop; ``Scenario.margins`` (the
generated controller step's own linearisation) where the arm is decoupled, and the coupled arm's own
linearisation where it is not; the compiled closed-loop runs.
"""

from __future__ import annotations

import json
import math
import os
import re
import shutil
import subprocess
from pathlib import Path

import numpy as np
import pytest
import scipy.optimize as so

import scarapid
from scarapid import ParameterError
from scarapid.cli import main
from scarapid.design.loop_shaping import loop_shaping
from scarapid.errors import DesignError

control = pytest.importorskip("control")

ROOT = Path(__file__).resolve().parent.parent
TS = 1e-3
#: frequencies of a sampled loop's response for python-control's margin, up to the Nyquist frequency: its
#: polynomial method is unreliable for sampled loops (python-control issue #523; on the Tustin case below it
#: reports a crossover at 25.7 rad/s, where |L| = 6.9), so the margin is taken on the loop's exact response
W_SAMPLED = np.geomspace(0.1, math.pi / TS, 2001)[:-1]
#: discretisation -> python-control's method of sample_system (as tests/test_digital_linear.py)
METHODS = {"backward_euler": "backward_diff", "tustin": "tustin", "forward_euler": "euler"}
#: Zhang's move with the payload held at 2 kg; the controller is each test's
MOVE = {
    "arm": {"model": "zhang", "m1": 10.0, "m2": 5.0},
    "reference": {"kind": "lspb", "start_m": [0.480, 0.254], "end_m": [0.127, 0.254], "t_f_s": 1.0,
                  "t_b_s": 1.0 / 3.0},
    "payload": {"kind": "constant", "mass_kg": 2.0},
    "simulation": {"method": "dopri5", "rtol": 1e-10, "atol": 1e-12, "t_end": 1.5, "output_dt": 0.001},
}
#: a pose of Zhang's arm (absolute link angles) with the elbow at a right angle: M_12 ~ cos(beta2 - beta1) = 0
DECOUPLED = [0.3, 0.3 + math.pi / 2]


def scenario(wc, pm, ratio=None, *, digital=None, reference=None, arm=None, simulation=None, kind="pid", **more):
    """Zhang's move (or ``reference``) under a loop-shaping PID: ``digital`` = (discretization, T_f, delay)."""
    ctrl = {"kind": kind, "design": "loop_shaping", "crossover_rad_s": wc, "phase_margin_deg": pm, **more}
    if ratio is not None:
        ctrl["integral_ratio"] = ratio
    if digital is not None:
        disc, Tf, delay = digital
        ctrl.update(sample_time_s=TS, discretization=disc, derivative_filter_s=Tf, delay_samples=delay)
    doc = {**MOVE, "controller": ctrl, "arm": {**MOVE["arm"], **(arm or {})}}
    if reference is not None:
        doc["reference"] = reference
    if simulation is not None:
        doc["simulation"] = simulation
    return scarapid.Scenario.from_mapping(doc)


def gains(sc):
    """(K_P, K_I, K_D) per joint from the 2 x 6 gain the loop runs (T_c = -K (int e, e, e_dot))."""
    K = -np.asarray(sc.controller.gain(sc))
    return [(K[k, 2 + k], K[k, k], K[k, 4 + k]) for k in range(2)]


def plant_data(sc):
    """(M_kk, C_k) per joint from the arm itself: its mass matrix at the reference's start, the payload at t = 0."""
    a, b, _, phi = sc.payload.law(sc)
    mp = a + b * math.sin(phi)
    ip, factor = sc.payload.inertia(sc)
    q0 = sc.reference_at([0.0])["q_d"][0]
    M = sc.arm.with_params(m_p=mp, I_p=ip + factor * mp).mass_matrix(q0)
    return [(M[k, k], sc.arm.params[f"C{k + 1}"]) for k in range(2)]


def independent_loop(J, B, KP, KI, KD, digital=None):
    """The loop gain plant x PID built with python-control (continuous, or sampled with T_s = TS)."""
    s = control.tf("s")
    P = 1 / (J * s**2 + B * s)
    if digital is None:
        return P * (KP + KI / s + KD * s)
    disc, Tf, delay = digital
    z = control.tf([1, 0], [1], TS)
    Pd = control.sample_system(P, TS, method="zoh")
    if Tf > 0:
        C = control.sample_system(KP + KI / s + KD * s / (Tf * s + 1), TS, method=METHODS[disc])
    else:  # K_D s is improper: the discrete s by hand
        sd = {"backward_euler": (z - 1) / (TS * z), "tustin": 2 / TS * (z - 1) / (z + 1)}[disc]
        C = KP + KI / sd + KD * sd
    return Pd * C * z**-1 if delay else Pd * C


def margin(L, digital):
    """python-control's margin (gm, pm, w_pc, w_gc) of a loop; a sampled one on its response at W_SAMPLED."""
    if digital is None:
        return control.margin(L)
    return control.margin(control.frd(L(np.exp(1j * W_SAMPLED * TS)), W_SAMPLED, dt=TS, smooth=True))


def crossings(f, lo, hi, n=4000):
    """Roots of f (vectorised) on a log grid over [lo, hi], each bracketed by a sign change and polished by brentq."""
    w = np.geomspace(lo, hi, n)
    v = f(w)
    return [so.brentq(lambda x: float(f(np.array([x]))[0]), w[i], w[i + 1], xtol=1e-14, rtol=1e-15)
            for i in np.flatnonzero(np.diff(np.sign(v)))]


CASES = {
    "continuous": dict(wc=[30.0, 80.0], pm=[60.0, 45.0]),
    "continuous, damped joints": dict(wc=[40.0, 100.0], pm=[50.0, 70.0], ratio=[3.0, 8.0],
                                      arm={"C1": 2.0, "C2": 0.5}),
    "backward Euler": dict(wc=[60.0, 80.0], pm=[50.0, 45.0], digital=("backward_euler", 0.0, 0)),
    "backward Euler, filter, delay": dict(wc=[100.0, 60.0], pm=[45.0, 60.0], digital=("backward_euler", 0.002, 1),
                                          arm={"C1": 1.0, "C2": 0.2}),
    "forward Euler, filter": dict(wc=[60.0, 80.0], pm=[55.0, 40.0], digital=("forward_euler", 0.003, 0)),
    "Tustin, filter, delay": dict(wc=[150.0, 200.0], pm=[45.0, 45.0], digital=("tustin", 0.002, 1)),
}


@pytest.mark.parametrize("case", list(CASES))
def test_margin_of_every_joint_is_the_specification(case):
    """python-control's margin of plant x PID: the crossover and the phase margin asked for, within 1 %.

    Measured: within 1e-9 (continuous: 1e-14); root finding of |L| = 1 finds the one crossover to 1e-9.
    """
    spec = CASES[case]
    sc = scenario(**spec)
    digital = spec.get("digital")
    for k, ((J, B), (KP, KI, KD)) in enumerate(zip(plant_data(sc), gains(sc))):
        wc, pm = spec["wc"][k], spec["pm"][k]
        L = independent_loop(J, B, KP, KI, KD, digital)
        gm, pm_got, wpc, wgc = margin(L, digital)
        assert wgc == pytest.approx(wc, rel=1e-2) and pm_got == pytest.approx(pm, rel=1e-2)
        assert wgc == pytest.approx(wc, rel=1e-6) and pm_got == pytest.approx(pm, abs=1e-5)

        def at(w, L=L):
            return np.asarray(L(np.exp(1j * w * TS)) if digital else L(1j * w))

        top = math.pi / TS * (1 - 1e-9) if digital else 1e3 * wc
        roots = crossings(lambda w, at=at: abs(at(w)) - 1.0, 1e-3 * wc, top)
        assert len(roots) == 1 and roots[0] == pytest.approx(wc, rel=1e-9)
        assert math.degrees(np.angle(at(np.array(roots))[0])) + 180.0 == pytest.approx(pm, abs=1e-7)
        # K_I = K_P omega_c / integral_ratio (default 5)
        assert KI == pytest.approx(KP * wc / (spec.get("ratio") or [5.0, 5.0])[k], rel=1e-12)


def test_the_reachable_phase_margins_are_those_of_the_closed_form():
    """Continuous: with K_P > 0, K_D >= 0, a PID on 1 / (J s^2 + B s) reaches PM in [atan(B / J w) - atan(1 / a),
    90 deg + atan(B / J w)) at w; outside it is refused with that range.

    Near the upper end K_P (and K_I = K_P w / a) tend to 0 and |L| falls below 1 at low frequency too: the
    design refuses such a loop as crossing 0 dB twice (here at 145 deg, 0.1 deg below the end)."""
    J, B, w, a = 0.93, 40.0, 30.0, 10.0
    lo = math.degrees(math.atan(B / (J * w)) - math.atan(1 / a))
    hi = 90.0 + math.degrees(math.atan(B / (J * w)))
    assert 0 < lo < hi < 180  # (heavy damping: the lower end is a positive margin)
    for pm in (lo + 0.1, (lo + hi) / 2):
        (KP, KI, KD) = loop_shaping([J], [B], w, pm, a).gains
        assert KP[0] > 0 and KD[0] >= 0
    with pytest.raises(DesignError, match=r"joint 1: the loop .* crosses 0 dB at 0.29\d+ rad/s too"):
        loop_shaping([J], [B], w, hi - 0.1, a)
    for pm in (lo - 0.1, hi + 0.1):
        with pytest.raises(DesignError, match=r"joint 1: phase_margin_deg\[0\] = .* out of a PID's reach") as err:
            loop_shaping([J], [B], w, pm, a)
        got = [float(x) for x in re.findall(r"reaches from (\S+) deg \(K_D = 0\) to (\S+) deg",
                                                           str(err.value))[0]]
        assert got == pytest.approx([lo, hi], rel=5e-4)  # (printed to 4 digits)


@pytest.mark.parametrize(
    ("changes", "error", "match"),
    [
        ({"phase_margin_deg": [95.0, 60.0]}, DesignError,
         r"loop_shaping', joint 1: phase_margin_deg\[0\] = 95 deg is out of a PID's reach at crossover_rad_s\[0\] "
         r"= 60 rad/s.* from -11.31 deg \(K_D = 0\) to 90 deg \(K_P = 0, excluded\)"),
        ({"phase_margin_deg": [60.0, 0.0]}, ParameterError, r"\[controller\] phase_margin_deg must be in \(0, 180\)"),
        ({"phase_margin_deg": [180.0, 60.0]}, ParameterError, r"phase_margin_deg must be in \(0, 180\)"),
        ({"phase_margin_deg": [math.nan, 60.0]}, ParameterError, r"phase_margin_deg\[0\] must be finite"),
        ({"crossover_rad_s": [0.0, 60.0]}, ParameterError, r"\[controller\] crossover_rad_s must be > 0"),
        ({"crossover_rad_s": [-60.0, 60.0]}, ParameterError, r"crossover_rad_s must be > 0"),
        ({"crossover_rad_s": [60.0, math.nan]}, ParameterError, r"crossover_rad_s\[1\] must be finite"),
        ({"crossover_rad_s": [60.0, math.inf]}, ParameterError, r"crossover_rad_s\[1\] must be finite"),
        ({"integral_ratio": [0.0, 5.0]}, ParameterError, r"integral_ratio must be > 0"),
        ({"crossover_rad_s": 60.0}, ParameterError, r"crossover_rad_s must be a list of 2 numbers"),
        ({"phase_margin_deg": None}, ParameterError,
         r"design = 'loop_shaping' needs crossover_rad_s and phase_margin_deg"),
        ({"design": "pole_placement", "p_per_s": [30.0, 30.0], "zeta": [1.0, 1.0], "omega_n_rad_s": [20.0, 20.0]},
         ParameterError, r"crossover_rad_s, phase_margin_deg and integral_ratio are the loop-shaping design's"),
        ({"sample_time_s": TS, "crossover_rad_s": [4000.0, 60.0]}, ParameterError,
         r"loop_shaping', crossover_rad_s\[0\] = 4000 rad/s must be below the Nyquist frequency pi / "
         r"sample_time_s = 3141.59 rad/s"),
        ({"sample_time_s": TS, "discretization": "tustin"}, DesignError,
         r"joint 1: .* not stable when closed .*a Tustin derivative without a filter has its pole at z = -1: give "
         r"derivative_filter_s > 0"),
        ({"sample_time_s": 0.01, "crossover_rad_s": [250.0, 60.0], "phase_margin_deg": [30.0, 60.0]}, DesignError,
         r"joint 1: phase_margin_deg\[0\] = 30 deg is out of a PID's reach at crossover_rad_s\[0\] = 250 rad/s"),
    ],
)
def test_impossible_specifications_are_refused_naming_the_key(changes, error, match):
    base = scenario([60.0, 60.0], [60.0, 60.0])
    mapping = {f"controller.{k}": v for k, v in changes.items()}
    with pytest.raises(error, match=match):
        base.with_(mapping)
    with pytest.raises(error, match=match):
        scarapid.load_scenario("zhang", {"controller": {"kind": "pid", "design": "loop_shaping",
                                                        "crossover_rad_s": [60.0, 60.0],
                                                        "phase_margin_deg": [60.0, 60.0], **changes}})
    assert base.controller.crossover_rad_s == (60.0, 60.0)  # the refused change changed nothing
    assert base.controller.phase_margin_deg == (60.0, 60.0) and base.controller.sample_time_s is None


@pytest.mark.parametrize("digital", [("backward_euler", 0.0, 0), ("forward_euler", 0.003, 0), ("tustin", 0.002, 1)])
def test_scenario_margins_are_the_design_where_the_arm_is_decoupled(digital):
    """Holding the elbow at a right angle (M_12 = 0, at rest) the sampled loop's own margins are the design's.

    ``Scenario.margins`` linearises the generated controller step and the ZOH plant of the coupled arm
    with the other joint closed; with M_12 = 0 that cut loop is the decoupled one the design shaped, and
    the two agree to 1e-6 in the crossover and 1e-5 deg in the margin (measured: 6e-11 and 7e-9 deg;
    what is left is the rounding of the step's Richardson-extrapolated Jacobian).
    """
    hold = {"kind": "hold", "q_rad": DECOUPLED}
    sc = scenario([60.0, 80.0], [50.0, 45.0], digital=digital, reference=hold)
    q0 = sc.reference_at([0.0])["q_d"][0]
    assert abs(sc.arm.with_params(m_p=2.0).mass_matrix(q0)[0, 1]) < 1e-15
    for m, wc, pm in zip(sc.margins(0.0), [60.0, 80.0], [50.0, 45.0]):
        assert m["gain_crossover_rad_s"] == pytest.approx(wc, rel=1e-6)
        assert m["phase_margin_deg"] == pytest.approx(pm, abs=1e-5)
    # the drive-level PID with its coupling torques off is decoupled along Zhang's move (J_eff is constant in
    # absolute link angles): its sampled loop at the start of the move is the design, to the same tolerance
    drive = scenario([40.0, 50.0], [60.0, 50.0], digital=digital, kind="drive_pid",
                     J_eff_kg_m2=[0.0060831, 0.0026601], J_eff_payload_kg=2.0,
                     motor_damping_Nm_s_rad=[0.1, 0.1], coupling=0.0)
    for m, wc, pm in zip(drive.margins(0.0), [40.0, 50.0], [60.0, 50.0]):
        assert m["gain_crossover_rad_s"] == pytest.approx(wc, rel=1e-6)
        assert m["phase_margin_deg"] == pytest.approx(pm, abs=1e-5)


def test_on_the_coupled_arm_the_margins_move_by_the_coupling_alone():
    """At the start of Zhang's move M_12^2 / (M_11 M_22) = 0.48: the loop of a joint cut at its torque, the other
    closed, is not the decoupled one the design shapes, and ``Scenario.margins`` reports its own margins.

    They equal (to 1e-6) the margins of the python-control interconnection of the arm's own coupled
    linearisation at the start (ZOH, exact tracking at t = 0) and the two designed discrete PIDs, so the
    whole difference is the coupling; the numbers are those docs/guide/loop-shaping.md prints.
    """
    digital = ("tustin", 0.002, 1)
    sc = scenario([60.0, 80.0], [50.0, 45.0], digital=digital)
    got = sc.margins(0.0)
    start = sc.reference_at([0.0])
    q0, qd0, qdd0 = (start[n][0] for n in ("q_d", "q_d_dot", "q_d_ddot"))
    arm = sc.arm.with_params(m_p=2.0)
    M = arm.mass_matrix(q0)
    assert M[0, 1] ** 2 / (M[0, 0] * M[1, 1]) == pytest.approx(0.48, abs=0.005)
    lin = arm.linearize(q0, qd0, arm.inverse_dynamics(q0, qd0, qdd0))
    Pd = control.sample_system(control.ss(lin.A, lin.B, np.hstack([np.eye(2), np.zeros((2, 2))]), 0), TS, "zoh")
    Cd = [independent_loop(1.0, 0.0, *g, digital) / control.sample_system(control.tf(1, [1, 0, 0]), TS, "zoh")
          for g in gains(sc)]  # (each joint's PID with its delay: the loop over a unit double integrator, divided)

    def cut(k, w):  # joint k's loop gain with the other joint's PID closed, at the frequencies w (rad/s)
        zz = np.exp(1j * np.atleast_1d(w) * TS)
        G = np.asarray(Pd(zz))  # (2, 2, n)
        C = [np.asarray(c(zz)) for c in Cd]
        Mk = [[C[i] * G[i, j] for j in range(2)] for i in range(2)]  # C_d P_d at the plant input
        o = 1 - k
        return Mk[k][k] - Mk[k][o] * Mk[o][k] / (1 + Mk[o][o])

    printed = (ROOT / "docs" / "guide" / "loop-shaping.md").read_text()
    for k, m in enumerate(got):
        (wgc,) = crossings(lambda w, k=k: np.abs(cut(k, w)) - 1.0, 1.0, math.pi / TS * (1 - 1e-9))
        pm = math.degrees(np.angle(cut(k, wgc)[0])) + 180.0
        assert m["gain_crossover_rad_s"] == pytest.approx(wgc, rel=1e-6)
        assert m["phase_margin_deg"] == pytest.approx(pm, abs=1e-5)
        row = f"| {k + 1} | {[60, 80][k]} rad/s, {[50, 45][k]}° | {wgc:.1f} rad/s, {pm:.1f}° |"
        assert row in printed, row
    # the coupled loops cross far from the specification: the coupling, not the design, limits the agreement
    assert got[0]["gain_crossover_rad_s"] < 0.85 * 60.0 and got[1]["gain_crossover_rad_s"] > 1.5 * 80.0
    # the inertias a joint sees with the other held (M_kk) and free (1 / (M^-1)_kk), as the page prints them
    free = 1.0 / np.diag(np.linalg.inv(M))
    assert (f"here {M[0, 0]:.2f} and {free[0]:.2f} kg·m² for joint 1, {M[1, 1]:.3f} and {free[1]:.3f} kg·m² for "
            "joint 2") in " ".join(printed.split())


def test_the_guide_prints_what_the_design_and_the_example_give():
    """docs/guide/loop-shaping.md: the refusal it quotes is the design's, the example's metrics are its run's."""
    page = " ".join((ROOT / "docs" / "guide" / "loop-shaping.md").read_text().split())
    with pytest.raises(DesignError) as err:
        scenario([60.0, 60.0], [95.0, 60.0])
    assert str(err.value) in page
    sc = scarapid.load_scenario(str(ROOT / "examples" / "loop_shaping_pid_on_zhang_move.toml"))
    m = sc.run().metrics
    assert m["requirement_met"] is True
    assert f"(|e(t_f)| = {m['e_tf_mm']:.3f} mm, J = {m['J_mm2']:.3f} mm²)" in page


def test_the_closed_loop_runs_stably_and_tracks():
    """Continuous PID shaped to 60 rad/s and 60 deg on both joints of Zhang's move (no disturbance, 2 kg).

    The coupled closed loop, linearised along the move and at rest after it, has every pole left of
    -8 1/s (measured: -8.84 1/s, the slowest pole near the PI corner omega_c / 5 = 12 rad/s); the
    compiled run's joint errors stay within 4.2 mrad (measured 3.95 and 3.79 mrad) and the tip ends
    within 0.06 mm of its target (measured 0.052 mm). The error is the reference's acceleration
    seen through 1 / (1 + L): with B = 0 the gains scale as K_P ~ J omega_c^2 (K_D ~ J omega_c,
    K_I ~ J omega_c^3), so the error falls towards omega_c^-2: doubling the crossover divides it by
    more than 3 (measured 3.5; 4 is the limit for a short, fast transient).
    """
    errors = []
    for wc in (60.0, 120.0):
        sc = scenario([wc, wc], [60.0, 60.0])
        res = sc.run()
        assert res.ok
        worst = max(np.max(np.linalg.eigvals(lin.A).real) for lin in sc.linearize(np.linspace(0.0, 1.5, 31)))
        errors.append(np.asarray(res.metrics["max_abs_e_rad"]))
        if wc == 60.0:
            assert worst < -8.0
            assert np.all(errors[0] <= 4.2e-3) and res.metrics["e_tf_mm"] <= 0.06
    assert np.all(errors[0] / errors[1] > 3.0)


def test_a_digital_loop_shaping_pid_runs_the_move():
    """Tustin, a 2 ms filter and a one-sample delay at 1 kHz, shaped to 150 / 200 rad/s and 45 deg.

    The sampled loop is stable along the move (every z-plane pole inside 0.995, measured 0.9907) and
    the run tracks: joint errors within 1.7 mrad (measured 0.70 and 1.55 mrad: joint 2 carries the
    coupling torques of joint 1's larger inertia), the tip within 5 um at t_f (measured 3.9 um).
    """
    sc = scenario([150.0, 200.0], [45.0, 45.0], digital=("tustin", 0.002, 1),
                  simulation={"method": "rk4", "dt": 0.00025, "output_dt": 0.001, "t_end": 1.5})
    worst = max(np.max(np.abs(lin.poles())) for lin in sc.linearize(np.linspace(0.0, 1.5, 16)))
    assert worst < 0.995
    res = sc.run()
    assert res.ok and np.all(np.asarray(res.metrics["max_abs_e_rad"]) <= 1.7e-3) and res.metrics["e_tf_mm"] <= 5e-3


#: Zhang's move under a continuous loop-shaping PID, as a file
SHAPED_TOML = """\
[arm]
model = "zhang"
m1 = 10.0
m2 = 5.0
[reference]
kind = "lspb"
start_m = [0.480, 0.254]
end_m = [0.127, 0.254]
t_f_s = 1.0
t_b_s = 0.3333333333333333
[controller]
kind = "pid"
design = "loop_shaping"
crossover_rad_s = [40.0, 40.0]
phase_margin_deg = [60.0, 60.0]
[payload]
kind = "constant"
mass_kg = 2.0
[simulation]
method = "ab4"
dt = 0.001
t_end = 1.0
"""


def test_batches_sweeps_and_the_command_line_take_the_designed_gains(tmp_path, capsys):
    """run_batch over the crossover equals the separate runs bit for bit; a sweep's rows and ``scarapid run
    --json`` carry the gains the design gave."""
    from scarapid._build import DIGEST
    from scarapid.sweeps import read_spec
    from scarapid.sweeps.layout import layout
    from scarapid.sweeps.runner import _probe, run_chunk

    path = tmp_path / "shaped.toml"
    path.write_text(SHAPED_TOML)
    base = scarapid.load_scenario(str(path))
    values = [[40.0, 40.0], [60.0, 50.0], [80.0, 70.0]]
    batch = scarapid.run_batch(base, {"controller.crossover_rad_s": values})
    assert batch.ok.all()
    K = []
    for i, wc in enumerate(values):
        one = base.with_({"controller.crossover_rad_s": wc})
        np.testing.assert_array_equal(batch[i].q, one.run().q)
        KP, KI, KD = loop_shaping(one.joint_inertia(2.0), one.joint_damping(), wc, [60.0, 60.0]).gains
        assert batch.controller_params["K13"]["values"][i] == -KP[0]
        assert batch.controller_params["K11"]["values"][i] == -KI[0]
        assert batch.controller_params["K26"]["values"][i] == -KD[1]
        K.append(one.controller.gain(one))
    s = read_spec({"scenario": "shaped.toml", "axis": [{"key": "controller.crossover_rad_s[1]",
                                                        "values": [40.0, 50.0]}]}, base_dir=tmp_path)
    table, _ = run_chunk(json.dumps(s.base.to_mapping(), sort_keys=True), 0, s.rows(0, s.n_runs),
                         layout(s, _probe(s)), 1, DIGEST)
    assert table.column("failed").to_pylist() == [None, None]
    assert table.column("controller.K24").to_pylist() == [K[0][1, 3], K[1][1, 3]]  # K_P2 at 40 and 50 rad/s
    # a payload sweep re-designs the gains unless design_payload_kg holds the design model's payload
    from scarapid.sweeps.cli import redesign_note

    over_payload = {"scenario": "shaped.toml", "axis": [{"key": "payload.mass_kg", "values": [1.0, 3.0]}]}
    note = redesign_note(read_spec(over_payload, base_dir=tmp_path))
    assert note is not None and "design = 'loop_shaping'" in note and "set [controller] design_payload_kg" in note
    held = read_spec({**over_payload, "set": {"controller.design_payload_kg": 2.0}}, base_dir=tmp_path)
    assert redesign_note(held) is None
    assert main(["run", str(path), "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["controller"]["params"]["K13"]["value"] == K[0][0, 2]
    assert out["controller"]["params"]["K26"]["value"] == K[0][1, 5]


def test_drive_pid_shapes_its_drive():
    """The drive-level PID is shaped on 1 / (J_eff s^2 + B_eff s) at the start pose (J_eff = J_m + r^2 M_kk,
    B_eff = B_m + r^2 C_k, the payload at t = 0), the same work as the pid kind's.

    At 80 / 100 rad/s and 60 / 50 deg Zhang's move meets his requirement (|e(t_f)| <= 2.5 mm, J <= 2.5 mm^2):
    measured 0.386 mm and 0.0509 mm^2, asserted within 0.4 mm and 0.06 mm^2.
    """
    wc, pm_asked = [80.0, 100.0], [60.0, 50.0]
    sc = scenario(wc, pm_asked, kind="drive_pid", J_eff_kg_m2=[0.0060831, 0.0026601],
                  J_eff_payload_kg=2.0, motor_damping_Nm_s_rad=[0.1, 0.1], arm={"C1": 0.5, "C2": 0.2})
    J_m, r = sc.controller.motor(sc)
    for k, ((M, C), KP, KI, KD) in enumerate(zip(plant_data(sc), *sc.controller.gains(sc))):
        gm, pm, wpc, wgc = control.margin(independent_loop(J_m + r**2 * M, 0.1 + r**2 * C, KP, KI, KD))
        assert wgc == pytest.approx(wc[k], rel=1e-9) and pm == pytest.approx(pm_asked[k], abs=1e-7)
    res = sc.run()
    assert res.ok and res.metrics["e_tf_mm"] <= 0.4 and res.metrics["J_mm2"] <= 0.06


def test_the_export_carries_the_designed_gains(tmp_path):
    """The exported C package holds the gains the design gave; its scenario.toml designs them again; with a C
    compiler its check replays scarapid's torques."""
    from scarapid.export import DOUBLE_TOLERANCE, export_controller

    sc = scarapid.load_scenario(str(ROOT / "examples" / "loop_shaping_pid_on_zhang_move.toml"))
    K = np.asarray(sc.controller.gain(sc))
    pkg = export_controller(sc, measure=False)
    assert pkg.params["K13"] == K[0, 2] and pkg.params["K26"] == K[1, 5] and pkg.params["K11"] == K[0, 0]
    assert f"  {float(K[0, 2])!r},  /* K13 */" in pkg.files[f"{pkg.name}_controller.c"]
    d = tmp_path / "pkg"
    pkg.write(d)
    again = scarapid.load_scenario(str(d / "scenario.toml"))
    np.testing.assert_array_equal(np.asarray(again.controller.gain(again)), K)
    if shutil.which("cc") is None or shutil.which("make") is None:
        return  # (no C tools here: the package cannot be built)
    env = {k: v for k, v in os.environ.items() if k not in ("LD_PRELOAD", "ASAN_OPTIONS", "UBSAN_OPTIONS")}
    proc = subprocess.run(["make", "-C", str(d), "check"], capture_output=True, text=True, env=env, timeout=600)
    assert proc.returncode == 0 and "PASS" in proc.stdout, proc.stdout + proc.stderr
    rel = [float(x) for x in re.findall(r"= (\S+) of the peak", proc.stdout)]
    assert len(rel) == 2 and max(rel) <= DOUBLE_TOLERANCE
