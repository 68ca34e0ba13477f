"""The discrete-time linearisation of sampled (digital) loops against independent constructions.

Independent facts used: the feedback interconnection, built with python-control, of the arm's own
linearisation (its generated forward-dynamics Jacobians, ``Arm.linearize``) discretised with a
zero-order hold and the discrete PID obtained from python-control's ``sample_system`` of
C(s) = K_P + K_I / s + K_D s / (T_f s + 1) (a one-sample delay as z^-1); the compiled simulation of the
nonlinear sampled loop under a small disturbance step; crossovers located by root finding on the loop
gain M_kk - M_ko (1 + M_oo)^-1 M_ok of that interconnection, evaluated point by point.
"""

from __future__ import annotations

import numpy as np
import pytest
import scipy.optimize as so

import scarapid
from scarapid import ParameterError
from scarapid.kernels import signature

control = pytest.importorskip("control")

TS = 1e-3
Q0 = [0.4, 1.1]
GAINS = {"KP": [400.0, 150.0], "KI": [2000.0, 800.0], "KD": [20.0, 6.0]}
#: discretisation -> python-control's method of sample_system
METHODS = {"backward_euler": "backward_diff", "tustin": "tustin", "forward_euler": "euler"}


def pid_scenario(discretization="backward_euler", Tf=0.0, delay=0, **more):
    """Zhang's arm (gravity switched on, so the loop holds a torque) holding Q0 under a diagonal digital PID."""
    return scarapid.load_scenario("zhang", {
        "arm.g_plane": 9.81, "reference.kind": "hold", "reference.q_rad": Q0,
        "controller": {"kind": "pid", **GAINS, "sample_time_s": TS, "delay_samples": delay,
                       "discretization": discretization, "derivative_filter_s": Tf},
        "simulation.t_end": 0.2, **more})


def independent_parts(sc, discretization, Tf, delay):
    """(P_d, C_d): the arm's ZOH discretisation from q-torque to q, and the discrete PID from e to torque."""
    prm = dict(zip(signature(sc.plan.rhs).params, sc.plan.p.tolist()))
    mp = prm["mp_mean"]
    arm = sc.arm.with_params(m_p=mp, I_p=prm["Ip_offset"] + prm["Ip_factor"] * mp)
    tau0 = arm.inverse_dynamics(Q0, [0.0, 0.0], [0.0, 0.0])  # the torque that holds Q0 against gravity
    lin = arm.linearize(Q0, [0.0, 0.0], tau0)
    P = control.ss(lin.A, lin.B, np.hstack([np.eye(2), np.zeros((2, 2))]), np.zeros((2, 2)))
    Pd = control.sample_system(P, TS, method="zoh")
    s, z = control.tf("s"), control.tf([1, 0], [1], TS)
    joints = []
    for k in range(2):
        KP, KI, KD = (GAINS[g][k] for g in ("KP", "KI", "KD"))
        if Tf > 0:
            C = control.sample_system(KP + KI / s + KD * s / (Tf * s + 1), TS, method=METHODS[discretization])
        else:  # K_D s is improper: substitute the discrete s by hand
            sd = {"backward_euler": (z - 1) / (TS * z), "tustin": 2 / TS * (z - 1) / (z + 1)}[discretization]
            C = KP + KI / sd + KD * sd
        joints.append(control.ss(C * z**-1 if delay else C))
    return Pd, control.append(*joints)


@pytest.mark.parametrize(
    ("discretization", "Tf", "delay"),
    [("backward_euler", 0.0, 0), ("backward_euler", 0.004, 0), ("tustin", 0.003, 0), ("forward_euler", 0.005, 0),
     ("backward_euler", 0.0, 1), ("tustin", 0.002, 1)],
)
def test_linearisation_equals_the_interconnection_of_zoh_plant_and_discrete_pid(discretization, Tf, delay):
    """Disturbance to joint angles, frequency response and impulse response, to 1e-10 of their size."""
    sc = pid_scenario(discretization, Tf, delay)
    sys = sc.linearize(0.1)
    assert sys.dt == TS and sys.nstates == 16 and sys.ninputs == 2
    assert sys.input_labels == ["T_d1", "T_d2"] and sys.state_labels[:4] == ["beta1", "beta2", "beta1_dot",
                                                                          "beta2_dot"]
    assert sys.state_labels[-2:] == ["tau_next1", "tau_next2"]
    Pd, Cd = independent_parts(sc, discretization, Tf, delay)
    want = control.feedback(Pd, Cd)  # u = T_d + tau, tau = C(z) e = -C(z) q: negative feedback
    got = sys[0:2, :]  # T_d -> q
    w = np.logspace(-1, np.log10(np.pi / TS), 200)[:-1]
    Hg, Hw = (np.asarray(control.frequency_response(g, w).complex) for g in (got, want))
    np.testing.assert_allclose(Hg, Hw, rtol=0, atol=1e-10 * np.max(np.abs(Hw)))
    T = np.arange(400) * TS
    for j in range(2):
        U = np.zeros((2, T.size))
        U[j, 0] = 1.0
        yg, yw = (control.forced_response(g, T=T, U=U).outputs for g in (got, want))
        np.testing.assert_allclose(yg, yw, rtol=0, atol=1e-10 * np.max(np.abs(yw)))
    # the closed loop is stable and its poles are the interconnection's (plus the memory's deadbeat zeros)
    p_want = np.sort_complex(want.poles())
    p_got = sys.poles()
    p_got = np.sort_complex(p_got[np.abs(p_got) > 1e-6])
    assert np.all(np.abs(p_want) < 1)
    np.testing.assert_allclose(p_got, p_want[np.abs(p_want) > 1e-6], atol=1e-7)


def test_encoder_linearises_to_the_identity_and_noise_is_left_out():
    plain = pid_scenario("tustin", 0.002, 1).linearize(0.1)
    sensed = pid_scenario("tustin", 0.002, 1, sensor={"encoder_counts_per_rev": [4096, 4096],
                                                       "noise_std_rad": 1e-4, "seed": 3}).linearize(0.1)
    np.testing.assert_array_equal(sensed.A, plain.A)
    np.testing.assert_array_equal(sensed.B, plain.B)


def test_delayed_loop_matches_the_simulated_small_signal_step_response():
    """A disturbance step through the compiled nonlinear sampled loop against forced_response of the linearisation.

    Tustin, a 2 ms derivative filter and a one-sample delay; dopri5 at rtol 1e-12. At 2 mN*m / -1 mN*m the
    angles move by ~6e-6 rad and agree to 3e-6 of that (measured 1.7e-6); a step a quarter as large
    agrees four times as closely: what is left is the loop's second-order nonlinearity.
    """
    errors = []
    for scale in (1.0, 0.25):
        Td = scale * np.array([2e-3, -1e-3])
        sc = pid_scenario("tustin", 0.002, 1, **{
            "arm.g_plane": 0.0, "disturbance": {"kind": "constant", "torque_Nm": Td.tolist()},
            "simulation.method": "dopri5", "simulation.rtol": 1e-12, "simulation.atol": 1e-15,
            "simulation.output_dt": TS, "simulation.t_end": 0.3})
        res = sc.run()
        k = np.rint(res.t / TS).astype(int)
        assert np.allclose(res.t, k * TS, atol=1e-12)
        sim = res.q - np.array(Q0)
        lin = sc.with_({"disturbance.kind": "none"}).linearize(0.0)
        want = control.forced_response(lin, T=k * TS, U=np.tile(Td[:, None], (1, k.size))).outputs[0:2].T
        peak = np.max(np.abs(want))
        assert peak > 1e-6 * scale
        errors.append(np.max(np.abs(sim - want)) / peak)
    assert errors[0] < 3e-6
    assert errors[0] / errors[1] == pytest.approx(4.0, rel=0.1)


def _crossings(f, w):
    """Roots of f on the grid w, each bracketed by a sign change and polished by brentq."""
    v = np.array([f(x) for x in w])
    return [so.brentq(f, w[i], w[i + 1], xtol=1e-14, rtol=1e-15) for i in np.flatnonzero(np.diff(np.sign(v)))]


@pytest.mark.parametrize(("discretization", "Tf", "delay"), [("backward_euler", 0.0, 0), ("tustin", 0.002, 1)])
def test_margins_equal_the_crossovers_of_the_loop_gain(discretization, Tf, delay):
    sc = pid_scenario(discretization, Tf, delay)
    Pd, Cd = independent_parts(sc, discretization, Tf, delay)

    def loop(k, w):  # the loop cut at joint k's torque: M = C_d P_d at the plant input, the other joint closed
        zz = np.exp(1j * w * TS)
        M = np.asarray(Cd(zz)) @ np.asarray(Pd(zz))
        o = 1 - k
        return M[k, k] - M[k, o] * M[o, k] / (1 + M[o, o])

    w = np.logspace(np.log10(np.pi / TS) - 5, np.log10(np.pi / TS), 4000)[:-1]
    got = sc.margins(0.1)
    assert [m["joint"] for m in got] == [1, 2]
    for k, m in enumerate(got):
        wgc = _crossings(lambda x, k=k: abs(loop(k, x)) - 1.0, w)
        wpc = [x for x in _crossings(lambda x, k=k: loop(k, x).imag, w) if loop(k, x).real < 0]
        assert len(wgc) == 1 and len(wpc) >= 1
        pm = np.degrees(np.angle(loop(k, wgc[0]))) + 180.0
        gms = [1.0 / abs(loop(k, x)) for x in wpc]
        i = int(np.argmin(np.abs(np.log(gms))))
        assert m["gain_crossover_rad_s"] == pytest.approx(wgc[0], rel=1e-8)
        assert m["phase_margin_deg"] == pytest.approx(pm, rel=1e-8)
        assert m["phase_crossover_rad_s"] == pytest.approx(wpc[i], rel=1e-8)
        assert m["gain_margin"] == pytest.approx(gms[i], rel=1e-8)
        assert m["gain_margin_dB"] == pytest.approx(20 * np.log10(gms[i]), rel=1e-8)
        assert 0.0 < m["phase_margin_deg"] < 180.0
    # a PID on an inertia is conditionally stable: the margin nearest 1 is the lower one (the gain may fall
    # to that factor)
    assert all(m["gain_margin"] < 1.0 for m in got)


def test_computed_torque_and_drive_pid_approach_their_continuous_poles():
    """ln(z) / T_s of the sampled loop tends to the continuous loop's poles as T_s shrinks (first order)."""
    # computed torque with distinct poles (s + 20)(s + 40)(s + 60) per joint (a repeated pole moves as T_s^(1/3))
    for ctrl in ({"kind": "ctc", "kp_per_s2": [4400.0] * 2, "kd_per_s": [120.0] * 2, "ki_per_s3": [48000.0] * 2},
                 None):
        base = scarapid.load_scenario("zhang", {"arm.g_plane": 9.81, "simulation.method": "dopri5",
                                                **({"controller": ctrl} if ctrl else {})})
        p_cont = np.sort_complex(base.linearize(0.5).poles())
        gaps = []
        for Ts in (2e-4, 1e-4):
            p = base.with_({"controller.sample_time_s": Ts}).linearize(0.5).poles()
            s = np.log(p[np.abs(p) > 1e-6]) / Ts
            gaps.append(max(np.min(np.abs(s - pc)) / abs(pc) for pc in p_cont))
        assert 0.4 < gaps[1] / gaps[0] < 0.6 and gaps[1] < 0.05, (ctrl, gaps)  # measured: 0.51 and 0.49


@pytest.mark.parametrize(
    ("overrides", "call", "match"),
    [
        ({"controller": {"kind": "smc", "sample_time_s": TS}}, "linearize", r"kind = 'smc' has no linear form"),
        ({"controller": {"kind": "smc", "sample_time_s": TS}}, "margins", r"kind = 'smc' has no linear form"),
        ({"controller": {"kind": "none", "sample_time_s": TS}}, "linearize", r"no state of exact tracking"),
        ({"controller.sample_time_s": TS, "actuator.torque_limit_Nm": [1e-3, 1e-3]}, "linearize",
         r"\[actuator\] torque_limit_Nm.*joint 1"),
        ({"controller.sample_time_s": None}, "margins", r"continuous loop.*sample_time_s"),
        ({"controller": {"kind": "smc"}}, "linearize", r"kind = 'smc' has no integral action"),
    ],
)
def test_bad_input_names_the_key(overrides, call, match):
    sc = scarapid.load_scenario("zhang", overrides)
    with pytest.raises(ParameterError, match=match):
        getattr(sc, call)(0.5)


def test_a_sampled_loop_takes_no_state_and_one_time_per_system():
    sc = pid_scenario()
    with pytest.raises(ParameterError, match=r"^x: a sampled"):
        sc.linearize(0.1, x=np.zeros(16))
    with pytest.raises(ParameterError, match=r"^u must be the 2 disturbance torques \(N\*m\)"):
        sc.linearize(0.1, u=[1.0, 2.0, 3.0])
    with pytest.raises(ParameterError, match=r"^t"):
        sc.margins(float("nan"))
    systems = sc.linearize([0.0, 0.1])
    assert [s.name for s in systems] == [f"{sc.plan.rhs}[0]", f"{sc.plan.rhs}[1]"]
    np.testing.assert_allclose(systems[0].A, systems[1].A, rtol=0, atol=1e-9)  # at rest: time-invariant
