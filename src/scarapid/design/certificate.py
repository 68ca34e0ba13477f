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

import itertools
import math
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

import numpy as np
from scipy.linalg import solve_continuous_lyapunov

from scarapid._io import CommandResult, json_writer
from scarapid._typing import ArrayLike, FloatArray, JSONDict
from scarapid.design.operating_set import ErrorBounds, Linearization, RiccatiDesign, error_bounds
from scarapid.design.riccati import Box, DesignPoint, theorem1_z
from scarapid.errors import ParameterError
from scarapid.kernels import as_matrix, evaluate, signature
from scarapid.model import Arm
from scarapid.scenario import Scenario

#: units of the gain K of T_c = -K (int e, e, e_dot), by column block
K_UNITS = "N*m/(rad*s) on int e, N*m/rad on e, N*m*s/rad on e_dot (the drive PID's: its own torque u)"
#: design sample of the LMI: times, payload masses (one where the range is a single value)
N_T, N_MP = 16, 3
#: independent random sample the LMI's solution is re-verified on, and its seed
N_VERIFY, SEED = 4000, 7
#: distinct random parameter points of the verification sample (when parameters vary)
N_VERIFY_PARAMS = 16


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
        key = tuple(changes.items())
        hit = self._varied.get(key)
        if hit is None:
            hit = DriveLinearization(self.rhs, self.base, (self.ref_name, self.ref_p), self.arm.with_params(**changes))
            if len(self._varied) > 4096:
                self._varied.clear()
            self._varied[key] = hit
        return hit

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


@dataclass(frozen=True)
class LoopForm:
    """The linear error form of a scenario's loop: its error dynamics, its gain, its operating set.

    ``riccati`` holds the design when the gain is Ngamsom's Riccati design (its P is Theorem 1's).
    """

    kind: str
    lin: Linearization
    K: FloatArray
    window_s: tuple[float, float]
    mp_range_kg: tuple[float, float]
    param_ranges: tuple[tuple[str, float, float], ...]
    riccati: RiccatiDesign | None = None

    def ab(self, t: ArrayLike, mp: ArrayLike, params: FloatArray | None = None) -> tuple[FloatArray, FloatArray]:
        """A (N, 6, 6) and B (N, 6, 2) at times t (s), masses mp (kg) and rows of the varied parameters.

        Parameters
        ----------
        t, mp : array_like
            Matching 1-D times (s) and payload masses (kg).
        params : ndarray, optional
            (N, len(param_ranges)) values of the varied parameters (default: the nominal arm).
        """
        t, mp = np.asarray(t, dtype=float).reshape(-1), np.asarray(mp, dtype=float).reshape(-1)
        if params is None or not self.param_ranges:
            return self.lin(t, mp)
        names = [n for n, _, _ in self.param_ranges]
        rows, where = np.unique(params, axis=0, return_inverse=True)
        A, B = np.empty((t.size, 6, 6)), np.empty((t.size, 6, 2))
        for r, row in enumerate(rows):
            sel = where.reshape(-1) == r
            A[sel], B[sel] = self.lin.varied(dict(zip(names, row.tolist())))(t[sel], mp[sel])
        return A, B

    def loops(self, t: ArrayLike, mp: ArrayLike, params: FloatArray | None = None) -> FloatArray:
        """Closed loops A - B K (N, 6, 6) at times t (s), masses mp (kg) and rows of the varied parameters.

        Parameters
        ----------
        t, mp : array_like
            Matching 1-D times (s) and payload masses (kg).
        params : ndarray, optional
            (N, len(param_ranges)) values of the varied parameters (default: the nominal arm).
        """
        A, B = self.ab(t, mp, params)
        acl: FloatArray = A - B @ self.K
        return acl

    def bounds(self) -> ErrorBounds:
        """The sampled bounds of A and B over the operating set (the design's, for a Riccati design)."""
        if self.riccati is not None:
            return self.riccati.bounds
        return error_bounds(self.lin, self.window_s, self.mp_range_kg, param_ranges=self.param_ranges)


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


def _periodic(sc: Scenario) -> tuple[float | None, str]:
    """(period s, '') of the scenario's own loop when its reference and payload are periodic, else (None, why)."""
    from scarapid.scenario.reference import Sinusoid

    ref = sc.reference
    if not isinstance(ref, Sinusoid):
        return None, f"the reference {ref.kind!r} is not periodic"
    w = set(ref.frequency_rad_s) - {0.0}
    if len(w) != 1:
        return None, "the joints' sinusoids have no common frequency" if w else "the reference holds still"
    period = 2 * math.pi / w.pop()
    _, b, wp, _ = sc.payload.law(sc)
    if b != 0 and wp > 0:
        cycles = period * wp / (2 * math.pi)
        if round(cycles) < 1 or abs(cycles - round(cycles)) > 1e-9 * cycles:
            return None, f"the payload's period {2 * math.pi / wp:.6g} s does not divide the reference's {period:.6g} s"
    return period, ""


def design_ab(form: LoopForm, periodic: bool) -> tuple[FloatArray, FloatArray]:
    """(A, B) of the LMI's design sample: a (t, m_p) grid at every corner of the parameter box.

    Parameters
    ----------
    form : LoopForm
        The loop.
    periodic : bool
        True when the window is one period (its end left out, as its start).
    """
    (t0, t1), (m0, m1) = form.window_s, form.mp_range_kg
    n_t = N_T if t1 > t0 else 1
    T, M = np.meshgrid(np.linspace(t0, t1, n_t, endpoint=not periodic), np.linspace(m0, m1, N_MP if m1 > m0 else 1),
                       indexing="ij")
    t, m = T.ravel(), M.ravel()
    if not form.param_ranges:
        return form.ab(t, m)
    corners = list(itertools.product(*[(lo, hi) if hi > lo else (lo,) for _, lo, hi in form.param_ranges]))
    out = [form.ab(t, m, np.tile(np.array(c, dtype=float), (t.size, 1))) for c in corners]
    return np.concatenate([a for a, _ in out]), np.concatenate([b for _, b in out])


def verify_ab(form: LoopForm, n: int = N_VERIFY, seed: int = SEED) -> tuple[FloatArray, FloatArray]:
    """(A, B) of an independent random sample of the operating set (uniform; parameters at 16 points).

    Parameters
    ----------
    form : LoopForm
        The loop.
    n : int
        Samples.
    seed : int
        Seed of the generator.
    """
    rng = np.random.default_rng(seed)
    (t0, t1), (m0, m1) = form.window_s, form.mp_range_kg
    t, m = rng.uniform(t0, t1, n), rng.uniform(m0, m1, n)
    if not form.param_ranges:
        return form.ab(t, m)
    pts = np.column_stack([rng.uniform(lo, hi, N_VERIFY_PARAMS) for _, lo, hi in form.param_ranges])
    return form.ab(t, m, pts[np.arange(n) % N_VERIFY_PARAMS])


def _closed(ab: tuple[FloatArray, FloatArray], K: FloatArray) -> FloatArray:
    acl: FloatArray = ab[0] - ab[1] @ K
    return acl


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
    from scarapid.design.commands import _tape_mp_max
    from scarapid.ngamsom.certify import floquet_of, lmi_on_samples, lmi_skipped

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
    from scarapid.design.commands import _set_text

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



# ---- design = "robust": the (rho, eta) with the largest certified decay rate -------------------------------------
#: bisection steps of the LMI in the robust design's search (its rates are compared at this one resolution)
ROBUST_BISECTIONS = 10


@dataclass(frozen=True)
class RobustDesign:
    """The Riccati design at the (rho, eta) with the largest sampled-LMI decay rate, with its certificate.

    ``decay_rate`` is the LMI's rate on the design sample (1/s), ``verified_rate`` the same P's
    worst rate on the independent random sample; ``searched`` lists every (rho, eta) looked at
    with the upper bound of its rate (the slowest sampled frozen eigenvalue) and its rate (None
    where the bound could not beat the best rate found, or no Lyapunov function exists).
    """

    design: RiccatiDesign
    decay_rate: float
    verified_rate: float
    P: FloatArray
    n_design: int
    n_verify: int
    rho_range: tuple[float, float]
    eta_range: tuple[float, float]
    grid: tuple[FloatArray, FloatArray]
    searched: tuple[tuple[float, float, float, float | None], ...]

    def to_dict(self) -> JSONDict:
        """JSON-safe: the design, its certificate (decay rates in 1/s, P), the search."""
        return {
            **self.design.to_dict(),
            "certificate": {
                "method": "common quadratic Lyapunov function of the sampled closed loops A - B K (LMI, "
                f"{ROBUST_BISECTIONS} bisections), re-verified on an independent random sample",
                "decay_rate_per_s": self.decay_rate,
                "verified_decay_rate_per_s": self.verified_rate,
                "holds": bool(self.verified_rate > 0),
                "n_design_samples": self.n_design,
                "n_verify_samples": self.n_verify,
                "P": self.P.tolist(),
            },
            "search": {
                "rho_range": list(self.rho_range),
                "eta_range": list(self.eta_range),
                "rho_grid": self.grid[0].tolist(),
                "eta_grid": self.grid[1].tolist(),
                "points": [{"rho": r, "eta": e, "rate_bound_per_s": u, "decay_rate_per_s": a}
                           for r, e, u, a in self.searched],
            },
        }


def robust_design(
    form: LoopForm, periodic: bool, rho_range: tuple[float, float], eta_range: tuple[float, float], n: int,
    guaranteed: Box | None = None,
) -> RobustDesign:
    """The (rho, eta) whose Riccati gain has the largest decay rate certified by the LMI on the sampled set.

    On a log-spaced n x n grid of (rho, eta), every gain K = eta rho B'P (the Riccati design on the
    sampled box) gets the LMI's best decay rate over the design sample of closed loops, in
    decreasing order of its upper bound (the slowest sampled frozen eigenvalue): a point whose
    bound does not exceed the best rate found cannot beat it and is not solved. From the best
    grid point a pattern search in (log rho, log eta) halves its step twice. The best design's P
    is re-verified on the independent random sample.

    Parameters
    ----------
    form : LoopForm
        The loop (its gain is not used): the error linearisation and the operating set.
    periodic : bool
        True when the window is one period.
    rho_range, eta_range : (float, float)
        The search domain (rho > 0, eta >= 1).
    n : int
        Grid values along each axis.
    guaranteed : Box, optional
        A guaranteed box of the operating set (the interval tape's) to design the gains on
        instead of the sampled box (the LMI stays on the sampled closed loops).

    Raises
    ------
    DesignError
        If no searched point has a common quadratic Lyapunov function on the sample.
    """
    from scarapid.design.operating_set import riccati
    from scarapid.design.riccati import care
    from scarapid.errors import DesignError
    from scarapid.ngamsom.certify import decay_rate, max_decay_lyapunov

    bounds = form.bounds()
    bx = bounds.box() if guaranteed is None else guaranteed
    ab = design_ab(form, periodic)
    grid = tuple(np.geomspace(lo, hi, n) if hi > lo else np.array([lo]) for lo, hi in (rho_range, eta_range))
    seen: dict[tuple[float, float], tuple[float, float | None]] = {}

    def gain(rho: float, eta: float) -> FloatArray:
        K: FloatArray = eta * rho * bx.B.T @ care(bx.A, bx.B, rho)
        return K

    def bound(rho: float, eta: float) -> float:
        return float(-np.linalg.eigvals(_closed(ab, gain(rho, eta))).real.max())

    best_rate = -math.inf
    best_point: tuple[float, float] | None = None

    def visit(points: list[tuple[float, float]]) -> None:
        nonlocal best_rate, best_point
        ubs = {p: bound(*p) for p in points if p not in seen}
        for p in sorted(ubs, key=lambda q: -ubs[q]):
            if ubs[p] <= best_rate or ubs[p] <= 0:  # cannot beat the best rate (or unstable somewhere)
                seen[p] = (ubs[p], None)
                continue
            alpha, _, _ = max_decay_lyapunov(_closed(ab, gain(*p)), bisections=ROBUST_BISECTIONS)
            seen[p] = (ubs[p], alpha)
            if alpha is not None and alpha > best_rate:
                best_rate, best_point = alpha, p

    visit([(float(r), float(e)) for r in grid[0] for e in grid[1]])
    if best_point is None:
        raise DesignError(
            f"design = 'robust': no (rho, eta) in rho_range [{rho_range[0]:g}, {rho_range[1]:g}] x eta_range "
            f"[{eta_range[0]:g}, {eta_range[1]:g}] has a common quadratic Lyapunov function on the sampled operating "
            "set; widen the ranges or narrow [uncertainty]"
        )
    steps = [math.log(hi / lo) / max(len(g) - 1, 1) / 2 for g, (lo, hi) in zip(grid, (rho_range, eta_range))]
    for _ in range(2):
        r0, e0 = best_point
        cand = []
        for dr, de in ((1, 0), (-1, 0), (0, 1), (0, -1)):
            r = min(max(r0 * math.exp(dr * steps[0]), rho_range[0]), rho_range[1])
            e = min(max(e0 * math.exp(de * steps[1]), eta_range[0]), eta_range[1])
            cand.append((r, e))
        visit(cand)
        steps = [s / 2 for s in steps]
    rho, eta = best_point
    d = riccati(form.lin, form.window_s, form.mp_range_kg, rho, eta, param_ranges=form.param_ranges, bounds=bounds,
                guaranteed=guaranteed)
    alpha, P, _ = max_decay_lyapunov(_closed(ab, d.K), bisections=ROBUST_BISECTIONS)
    assert P is not None and alpha is not None  # the same problem solved above
    verify = _closed(verify_ab(form), d.K)
    searched = tuple((r, e, u, a) for (r, e), (u, a) in seen.items())
    return RobustDesign(d, alpha, float(decay_rate(P, verify).min()), P, len(ab[0]), len(verify), rho_range,
                        eta_range, (grid[0], grid[1]), searched)
