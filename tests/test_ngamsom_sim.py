"""Nonlinear closed-loop simulations of SPEC §5 against an independent reference."""

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from scarapid.errors import ParameterError
from scarapid.ngamsom import paper
from scarapid.ngamsom.error_dynamics import arm
from scarapid.ngamsom.simulate import (
    HALF_PERIOD,
    control_torque,
    disturbance,
    initial_state,
    paper_metrics,
    run,
    tracking_error,
)
from tests.test_ngamsom_dynamics import printed_eq1

K_MP = 0.3 * 3.45
PRM = arm().params


def reference(case, phase, t_end, K=paper.K):
    """solve_ivp (DOP853, tight) of the printed Eq. 1, restarted at every switch."""
    breaks, u = disturbance(phase, t_end)
    edges = np.concatenate([[0.0], breaks, [t_end]])
    x = initial_state(case)
    out = []
    for s in range(len(edges) - 1):
        Td = u[s]

        def f(t, x, Td=Td):
            r = np.array([np.sin(t), np.cos(t)])
            rd = np.array([np.cos(t), -np.sin(t)])
            e, ed = x[2:4], x[4:6]
            q, qd = r - e, rd - ed
            M, Cv = printed_eq1(q, qd, K_MP * (np.sin(t) + 1), PRM)
            qdd = np.linalg.solve(M, -K @ x + Td - Cv)
            return np.concatenate([e, ed, -r - qdd])

        sol = solve_ivp(
            f, (edges[s], edges[s + 1]), x, method="DOP853", rtol=1e-12, atol=1e-12, dense_output=True
        )
        x = sol.y[:, -1]
        out.append(sol)
    return edges, out


def ref_at(edges, sols, t):
    i = np.clip(np.searchsorted(edges, t, side="right") - 1, 0, len(sols) - 1)
    return np.array([sols[k].sol(tt) for k, tt in zip(i, t, strict=True)])


@pytest.mark.parametrize("case,phase", [(1, "+-"), (2, "-+")])
def test_compiled_simulation_matches_tight_reference(case, phase):
    t_end = 3.0
    edges, sols = reference(case, phase, t_end)
    # RK4 with pi/10/800 s steps (about 0.39 ms): its error is below 1e-6 rad there
    for method in ("dopri5", "rk4"):
        r = run(case, phase, method=method, t_end=t_end, dt_out=1e-3, substeps=800)
        keep = r.t <= t_end
        ref = ref_at(edges, sols, r.t[keep])
        err = np.max(np.abs(r.x[keep][:, 2:4] - ref[:, 2:4]))
        assert err < 1e-6, (method, err)


def test_switch_times_are_honoured():
    breaks, u = disturbance("+-", 20.0)
    np.testing.assert_allclose(breaks, HALF_PERIOD * np.arange(1, 64), rtol=0, atol=1e-14)
    assert breaks[-1] < 20 and u.shape == (64, 2)
    np.testing.assert_array_equal(u[0], [5, -5])
    np.testing.assert_array_equal(u[1:], -u[:-1])
    # the integrated solution has the kink of the torque step exactly at the switches:
    # e_ddot jumps by -(-M^-1 dT) across t_k; compare one-sided slopes of e_dot
    r = run(2, "++", t_end=1.0, dt_out=1e-5, rtol=1e-12, atol=1e-14)
    for tk in breaks[:3]:
        i = int(round(tk / 1e-5))
        # t grid does not contain t_k exactly; use the neighbours around it
        left = (r.x[i - 1, 4:6] - r.x[i - 3, 4:6]) / (r.t[i - 1] - r.t[i - 3])
        right = (r.x[i + 3, 4:6] - r.x[i + 1, 4:6]) / (r.t[i + 3] - r.t[i + 1])
        q = np.array([np.sin(tk), np.cos(tk)]) - r.x[i, 2:4]
        M, _ = printed_eq1(q, np.zeros(2), K_MP * (np.sin(tk) + 1), PRM)
        seg = int(np.searchsorted(breaks, tk - 1e-9, side="right"))
        dT = disturbance("++", 1.0)[1]
        jump = -np.linalg.solve(M, dT[seg + 1] - dT[seg])
        np.testing.assert_allclose(right - left, jump, rtol=2e-2, atol=0.5)


def test_metrics_have_the_issue_keys_and_consistent_values():
    r = run(2, "+-", dt_out=1e-3)
    m = paper_metrics(r)
    for k in (
        "t_enter_band_s",
        "max_e_after_6s_rad",
        "max_Tc_Nm",
        "max_Tc_after_0p5s_Nm",
        "max_Tc_after_6s_Nm",
    ):
        assert k in m
    # the initial torque is -K x(0) exactly
    np.testing.assert_allclose(control_torque(r)[0], -paper.K @ initial_state(2))
    assert m["max_Tc_Nm"][0] >= abs(control_torque(r)[0, 0])
    after = r.t >= m["t_enter_band_s"]
    assert np.all(np.abs(tracking_error(r)[after]) <= 0.02)
    assert max(m["max_e_after_6s_rad"]) <= 0.02


def test_bad_simulation_inputs():
    with pytest.raises(ParameterError, match="phase"):
        run(1, "+")
    with pytest.raises(ParameterError, match="phase"):
        run(1, "x-")
    with pytest.raises(ParameterError, match="case"):
        run(3, "++")
    with pytest.raises(ParameterError, match="k_mp"):
        run(1, "++", k_mp=-1.0)
