"""Certificates of a scenario's loop over its operating set: ``scarapid certify``.

A loop has a linear error form when its controller's torque is T_c = -K x on the error state
x = (int e, e, e_dot): the PID (``kind = "pid"``, continuous), no control (K = 0), and Zhang's
drive-level PID (formulation I), whose plant is the arm behind the drive (its A and B come from
the generated closed loop's Jacobian at zero error and zero torque, with the gains set to zero
and to one). The error dynamics x_dot = (A(t, m_p, p) - B(t, m_p, p) K) x over the operating set
(``[uncertainty]``) are then certified as :mod:`scarapid.ngamsom.certify` certifies the paper's:

* Theorem 1 on the box of the bounds (sampled; on Ngamsom's presets the guaranteed box of the
  interval tape), with the Riccati design's P, or for given gains the P of the Lyapunov
  equation of the box's centre loop; the vertex test and the frozen corners of the same box;
* the LMI: a common quadratic Lyapunov function of the sampled closed loops with the best decay
  rate, re-verified on an independent random sample (needs the ``lmi`` extra);
* Floquet multipliers over one period where the reference (and the scenario's own payload) is
  periodic;
* with ``continuum``, on Ngamsom's presets, the certificate for every t and m_p verified
  rigorously over the interval tape (:mod:`scarapid.ngamsom.continuum`).
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from typing import Any

import numpy as np
from scipy.linalg import solve_continuous_lyapunov

from scarapid._io import CommandResult, json_writer
from scarapid._typing import ArrayLike, FloatArray, JSONDict
from scarapid.design.lyapunov import floquet_of, lmi_on_samples, lmi_skipped
from scarapid.design.operating_set import ErrorBounds, Linearization, varied_memo
from scarapid.design.riccati import Box, DesignPoint, theorem1_z
from scarapid.design.robust import LoopForm, _closed, design_ab, verify_ab
from scarapid.errors import ParameterError
from scarapid.kernels import as_matrix, evaluate, signature
from scarapid.model import Arm
from scarapid.scenario import Scenario
from scarapid.scenario.core import _periodic

#: units of the gain K of T_c = -K (int e, e, e_dot), by column block
K_UNITS = "N*m/(rad*s) on int e, N*m/rad on e, N*m*s/rad on e_dot (the drive PID's: its own torque u)"


class DriveLinearization:
    """A(t, m_p), B(t, m_p) of the error dynamics of the arm behind Zhang's drive (formulation I), batched.

    The generated closed loop x = (q, q_dot, z) is linearised at q = q_d(t), q_dot = q_d_dot(t),
    z = 0 with every gain zero (so at zero torque, as :class:`ErrorLinearization`), and again with
    K_P = 1 on both joints: the difference is B times the unit gain. Both are mapped to the error
    state (z, e, e_dot) = (z, q_d - q, q_d_dot - q_dot). B is per unit of the drive's torque u
    (u = K_P e + K_I z + K_D e_dot).

    Parameters
    ----------
    rhs : str
        The generated closed loop (``*_drive_pid_rhs``).
    p : ndarray
        Its parameter vector (the scenario's).
    reference : tuple
        (name of the generated reference function, its parameter row).
    arm : Arm
        The arm the parameters are of.
    """

    def __init__(self, rhs: str, p: FloatArray, reference: tuple[str, FloatArray], arm: Arm) -> None:
        from scarapid.scenario.loops import closed_loop_entry

        self.rhs, self.arm = rhs, arm
        self.jac = closed_loop_entry(rhs)["jac_x"]
        self.names = list(signature(rhs).params)
        self.n = 2
        self.ref_name, self.ref_p = reference
        base = np.array(p, dtype=float).reshape(-1).copy()
        for name in self.names:
            if name in arm.params:
                base[self.names.index(name)] = arm.params[name]
        for g in ("KP", "KI", "KD"):
            for k in (1, 2):
                base[self.names.index(f"{g}{k}")] = 0.0
        base[self.names.index("mp_amp")] = 0.0
        self.base = base
        self._varied: dict[tuple[tuple[str, float], ...], DriveLinearization] = {}

    def varied(self, changes: Mapping[str, float]) -> DriveLinearization:
        """The linearisation with some arm parameters changed (derived defaults follow), the drive kept (cached).

        Parameters
        ----------
        changes : mapping
            New parameter values by name (SI units).
        """
        return varied_memo(self._varied, changes, lambda: DriveLinearization(
            self.rhs, self.base, (self.ref_name, self.ref_p), self.arm.with_params(**changes)))

    def __call__(self, t: ArrayLike, mp: ArrayLike) -> tuple[FloatArray, FloatArray]:
        """A (N, 6, 6) and B (N, 6, 2) at matching times t (s) and payload masses mp (kg)."""
        t = np.ascontiguousarray(np.atleast_1d(np.asarray(t, dtype=float)).reshape(-1, 1))
        mp = np.atleast_1d(np.asarray(mp, dtype=float)).reshape(-1)
        out = dict(zip([n for n, _ in signature(self.ref_name).outputs], evaluate(self.ref_name, t, self.ref_p)))
        N, n = t.shape[0], self.n
        x = np.hstack([out["q_d"], out["q_d_dot"], np.zeros((N, n))])
        p = np.tile(self.base, (N, 1))
        p[:, self.names.index("mp_mean")] = mp
        u = np.zeros((1, 2))
        J0 = as_matrix(evaluate(self.jac, t, x, u, p)[0], (3 * n, 3 * n))
        for k in (1, 2):
            p[:, self.names.index(f"KP{k}")] = 1.0
        J1 = as_matrix(evaluate(self.jac, t, x, u, p)[0], (3 * n, 3 * n))
        S = np.zeros((3 * n, 3 * n))  # (z, e, e_dot) = S (q, q_dot, z) + (0, q_d, q_d_dot)
        S[0:n, 2 * n :], S[n : 2 * n, 0:n], S[2 * n :, n : 2 * n] = np.eye(n), -np.eye(n), -np.eye(n)
        A = S @ J0 @ S.T  # S is a signed permutation: S^-1 = S'
        B = (S @ (J1 - J0) @ S.T)[:, :, n : 2 * n]  # u_k = 1 * e_k: B's column k is the e_k column
        return A, B


def _no_linear_form(kind: str) -> str:
    why = {
        "smc": "sliding mode switches on s = e_dot + lambda e through k sat(s/phi) around a model-based "
        "equivalent control: its torque is not -K x of the error state, so there is no A - B K to certify",
        "ctc": "computed torque cancels the arm through its internal model, M_hat (q_d_ddot + ...) + h_hat: "
        "its torque is not -K x of the error state, so there is no A - B K to certify",
    }
    return why.get(kind, f"kind {kind!r} has no linear error form T_c = -K (int e, e, e_dot)")


def loop_form(sc: Scenario) -> LoopForm:
    """The linear error form of the scenario's loop over its operating set.

    Parameters
    ----------
    sc : Scenario
        A two-joint scenario with a continuous PID (``pid``, ``drive_pid`` formulation I) or no control.

    Raises
    ------
    ParameterError
        For a controller with no linear error form (sliding mode, computed torque: says why), a
        digital controller, or the drive PID's formulation II.
    """
    from scarapid.scenario.core import _error_lin, _operating_set

    c: Any = sc.controller  # the kinds' own methods (gain, gains, design_of) are read by kind below
    kind = type(c).kind
    if kind in ("smc", "ctc"):
        raise ParameterError(f"[controller] kind = {kind!r}: no certificate: {_no_linear_form(kind)}")
    if getattr(c, "sample_time_s", None) is not None:
        raise ParameterError(
            "[controller] sample_time_s: the certificates are of the continuous loop; a digital controller's "
            "sampled loop is not covered (remove sample_time_s to certify its continuous counterpart)"
        )
    arm_lin, window, mp_range, ranges = _operating_set(
        sc.arm_spec, sc.reference, sc.payload, sc.uncertainty, sc.t_end
    )
    lin: Linearization = arm_lin
    riccati = None
    if kind == "pid":
        K: FloatArray = np.array(c.gain(sc), dtype=np.float64)
        if getattr(c, "design", None) in ("riccati", "robust"):
            riccati = c.design_of(sc)
    elif kind == "none":
        K = np.zeros((2, 6))
    elif kind == "drive_pid":
        if getattr(c, "formulation", "I") != "I":
            raise ParameterError("[controller] formulation = 'II': the certificates take the drive PID's "
                                 "formulation 'I' (state (q, q_dot, int e)); Eq. 36's differentiated form has no "
                                 "integral state")
        KP, KI, KD = c.gains(sc)
        K = -np.hstack([np.diag(KI), np.diag(KP), np.diag(KD)])
        el = _error_lin(sc.arm_spec, sc.reference, sc.payload, ())
        lin = DriveLinearization(sc.plan.rhs, sc.plan.p, (el.ref_name, el.ref_p), sc.arm)
    else:
        raise ParameterError(f"[controller] kind = {kind!r}: no certificate: {_no_linear_form(kind)}")
    if lin.n != 2:
        raise ParameterError(f"certify: the certificates take two joints; arm {sc.arm.name!r} has {lin.n}")
    return LoopForm(kind, lin, K, window, mp_range, ranges, riccati)


def lyapunov_p(bx: Box, K: FloatArray) -> FloatArray | None:
    """P with A_c'P + P A_c = -2I for the box's centre closed loop A_c (None if A_c is not Hurwitz).

    Parameters
    ----------
    bx : Box
        The uncertain model.
    K : ndarray
        The gain.
    """
    A, B = bx.A.copy(), bx.B.copy()
    for kind, i, k, w in bx.elems:
        (A if kind == 0 else B)[int(i), int(k)] += 0.5 * w
    Ac = A - B @ K
    if np.linalg.eigvals(Ac).real.max() >= 0:
        return None
    S = solve_continuous_lyapunov(Ac.T, -2.0 * np.eye(Ac.shape[0]))
    P: FloatArray = np.asarray((S + S.T) / 2, dtype=np.float64)
    return P if np.linalg.eigvalsh(P)[0] > 0 else None


def box_certificates(bx: Box, K: FloatArray, P: FloatArray | None, source: str) -> JSONDict:
    """Theorem 1's max eig Z, the vertex test and the frozen corners of one box for gain K and Lyapunov matrix P.

    Parameters
    ----------
    bx : Box
        The uncertain model.
    K : ndarray
        The gain.
    P : ndarray or None
        The Lyapunov matrix (None: no P, Theorem 1 and the vertex test not applicable).
    source : str
        Where P comes from (reported).
    """
    from scarapid.ngamsom.certify import frozen_corners, vertex_test

    out: JSONDict = {"frozen_corners": frozen_corners(bx, K)}
    if P is None:
        out["theorem1"] = {"applicable": False, "reason": "the box's centre closed loop is not Hurwitz: no P"}
        return out
    Z = theorem1_z(bx, P, K, -1.0)
    zmax = float(np.linalg.eigvalsh(Z)[-1])
    d = DesignPoint(math.nan, math.nan, "correct", bx.source, P, K, Z, zmax, np.linalg.eigvals(bx.A - bx.B @ K))
    out["theorem1"] = {"applicable": True, "max_eig_Z": zmax, "certified": bool(zmax < 0), "P_source": source}
    out["vertex"] = vertex_test(bx, d)
    return out


def certify_cmd(sc: Scenario, *, continuum: bool = False, lmi: bool = True, rate_tol: float = 1e-3) -> CommandResult:
    """Theorem 1, the vertex test, the frozen corners, the LMI, Floquet (and the continuum) of a scenario's loop.

    Parameters
    ----------
    sc : Scenario
        The scenario (its ``[uncertainty]`` section, if any, is the operating set).
    continuum : bool
        Add the certificate for every t and m_p verified over the interval tape (Ngamsom's presets only).
    lmi : bool
        Compute the LMI certificate (skipped with a note anyway without the ``lmi`` extra).
    rate_tol : float
        Decay-rate tolerance of the continuum certificate, 1/s.
    """
    from scarapid.robust.commands import _tape_mp_max

    form = loop_form(sc)
    b = form.bounds()
    tape = None
    if form.kind == "pid":
        try:
            tape = _tape_mp_max(sc, b, "--continuum")
        except ParameterError:
            if continuum:
                raise
    elif continuum:
        raise ParameterError(f"--continuum: the interval tape of the error dynamics of the {form.kind!r} loop is not "
                             "generated yet; the shipped tape covers Ngamsom's arm under T_c = -K x (kind = 'pid')")
    if continuum:
        skipped_c = lmi_skipped(True)
        if skipped_c is not None:
            raise ParameterError(f"--continuum needs the SDP: {skipped_c}")
    if tape is not None:
        from scarapid.ngamsom.bounds import outer_box

        bx, box = outer_box(tape), "guaranteed"
    else:
        bx, box = b.box(), "sampled"
    P: FloatArray | None
    if form.riccati is not None:
        P, source = form.riccati.P, f"the Riccati design at (rho, eta) = ({form.riccati.rho:g}, {form.riccati.eta:g})"
    else:
        P, source = lyapunov_p(bx, form.K), "the Lyapunov equation A_c'P + P A_c = -2I of the box's centre loop"
    data: JSONDict = {
        "scenario": sc.name,
        "controller": {"kind": form.kind, "K": form.K.tolist(), "K_units": K_UNITS,
                       **({"design": form.riccati.to_dict()} if form.riccati is not None else {})},
        "window_s": list(form.window_s),
        "mp_range_kg": list(form.mp_range_kg),
        "param_ranges": {n: [lo, hi] for n, lo, hi in form.param_ranges},
        "box": box,
        **box_certificates(bx, form.K, P, source),
    }
    period, why = _periodic(sc)
    skipped = lmi_skipped(lmi)
    if skipped is None:
        design = _closed(design_ab(form, period is not None and form.window_s == (0.0, period)), form.K)
        res = lmi_on_samples(design, lambda: _closed(verify_ab(form), form.K))
        data["lmi"] = {**res.to_dict(), "P": None if res.P is None else res.P.tolist()}
    else:
        data["lmi_skipped"] = skipped
    if period is not None:
        a, bb, w, phi = sc.payload.law(sc)
        lin = form.lin

        def own(t: FloatArray) -> FloatArray:
            A, B = lin(t, a + bb * np.sin(w * t + phi))
            acl: FloatArray = A - B @ form.K
            return acl

        data["floquet"] = {**floquet_of(own, period), "payload": "the scenario's own m_p(t), the arm's nominal values"}
    else:
        data["floquet_skipped"] = why
    lines = _lines(sc, form, b, data, box)
    if continuum:
        from scarapid.ngamsom.continuum import certify_continuum

        assert tape is not None  # _tape_mp_max raised otherwise
        c = certify_continuum(form.K, tape, rate_tol=rate_tol)
        data["continuum"] = {**c.to_dict(), "K": form.K.tolist()}
        lines.append(_continuum_line(c.certified, c.decay_rate, c.cells, c.sampled_rate, c.failing_cell, tape))
    data["certified"] = _verdict(data)
    lines.append(f"  verdict: {data['certified']['text']}")
    name = f"{sc.name or 'scenario'}_certify.json"
    result = CommandResult(data, "\n".join(lines), {name: json_writer(data)})
    if skipped is not None and skipped != "--no-lmi":
        result.notes.append(f"the LMI certificate was skipped: {skipped}")
    return result


def _verdict(data: JSONDict) -> JSONDict:
    """Which certificates hold: the box (Theorem 1, the vertex test), the sampled LMI, Floquet, the continuum."""
    th, lm = data["theorem1"], data.get("lmi")
    out: JSONDict = {
        "theorem1": bool(th.get("certified", False)),
        "vertex": bool(data.get("vertex", {}).get("certified", False)),
        "lmi_sampled": None if lm is None else bool(lm["lmi_holds_on_dense_sample"]),
        "floquet": None if "floquet" not in data else bool(data["floquet"]["stable"]),
        "continuum": None if "continuum" not in data else bool(data["continuum"]["certified"]),
    }
    held = [k for k, v in out.items() if v]
    out["text"] = ("holds: " + ", ".join(held)) if held else "no certificate holds"
    if out["lmi_sampled"] is None:
        out["text"] += " (the LMI was not computed)"
    return out


def _continuum_line(certified: bool, rate: float | None, cells: int, sdp: float | None, failing: JSONDict | None,
                    mp: float) -> str:
    head = f"  continuum (every t in [0, 2 pi] s, m_p in [0, {mp:.4g}] kg): "
    if certified:
        return f"{head}certified decay rate {rate:.4f} 1/s over {cells} cells (sampled-hull SDP rate {sdp:.4f} 1/s)"
    f = failing or {}
    where = ""
    if "t_s" in f:
        (t0, t1), (m0, m1) = f["t_s"], f["mp_kg"]
        where = f"cell t in [{t0:.4g}, {t1:.4g}] s, m_p in [{m0:.4g}, {m1:.4g}] kg: "
    return f"{head}not certified; {where}{f.get('reason', '')}"


def _lines(sc: Scenario, form: LoopForm, b: ErrorBounds, data: JSONDict, box: str) -> list[str]:
    from scarapid.robust.commands import _set_text

    th, fc = data["theorem1"], data["frozen_corners"]
    lines = [f"certificates of {sc.name or 'the scenario'} ({form.kind} loop) over {_set_text(b)}"]
    if th["applicable"]:
        v = data["vertex"]
        lines += [
            f"  Theorem 1 on the {box} box (P of {th['P_source']}): max eig Z = {th['max_eig_Z']:.6g}",
            f"  vertex test over {v['n_corners']} corners: max eig = {v['vertex_max_eig']:.6g}",
        ]
    else:
        lines.append(f"  Theorem 1 on the {box} box: not applicable ({th['reason']})")
    lines.append(f"  frozen corners: {fc['n_unstable']} of {fc['n_corners']} unstable "
                 f"(max real eig {fc['max_real_eig']:.4g} 1/s)")
    if "lmi" in data:
        lm = data["lmi"]
        if lm["lmi_alpha_per_s"] is None:
            lines.append(f"  LMI over {lm['n_design_samples']} sampled closed loops: {lm['status']}")
        else:
            lines.append(f"  LMI over {lm['n_design_samples']} sampled closed loops: decay rate "
                         f"{lm['lmi_alpha_per_s']:.6g} 1/s; re-verified on {lm['n_verify_samples']} random samples: "
                         f"{lm['lmi_alpha_verified_per_s']:.6g} 1/s")
    else:
        lines.append(f"  LMI skipped: {data['lmi_skipped']}")
    if "floquet" in data:
        fl = data["floquet"]
        lines.append(f"  Floquet over {fl['period_s']:.6g} s: max |multiplier| = {fl['max_multiplier_abs']:.4g} "
                     f"(stable: {fl['stable']})")
    else:
        lines.append(f"  Floquet skipped: {data['floquet_skipped']}")
    return lines
