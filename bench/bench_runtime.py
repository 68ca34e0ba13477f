"""Families built at run time (scarapid._runtime): build from nothing, load again, and run as fast as shipped.

- ``runtime_build_s``: what the Zhang preset scenario needs (its closed loop with its Jacobian, outputs and
  exact-tracking state, the arm's mass matrix, forward and inverse kinematics), derived, compiled and
  checked into an empty cache by a fresh process on one core (bench/run.py pins the process; the
  compiler inherits it). Contract: <= 30 s.
- ``cache_load_s``: the same family loaded again by a fresh process: the ``build`` call, once the package
  and its compiled core are imported (their import, which any use of scarapid pays, is reported beside
  it as ``import_s``). Contract: <= 0.2 s.
- ``runtime_vs_shipped``: the Zhang preset with its arm written as a TOML chain (``[[arm.joints]]``: the
  chain's closed loop derived from its template and built at run time, into an empty cache) against the
  shipped preset, on a 2000-simulation batch of the closed loop (payload and link length varied alike),
  timed in alternating pairs; ratio = shipped time / chain time. Contract: >= 0.95.
- ``scara4_build_s``: ``scarapid.load_arm("examples/arms/scara4.toml")`` (the 4-axis SCARA's arm-level family,
  keyed by its structure) from an empty cache in a fresh process, as ``runtime_build_s``; ``scara4_load_s`` the
  same call again in a fresh process (loaded from the cache; ``import_s`` beside it).
- ``scara4_fd_single_vs_pinocchio``: one point of ``arm.forward_dynamics`` from Python against
  ``pinocchio.aba`` on the model of the same URDF (and ``arm.mass_matrix`` against ``pinocchio.crba``,
  ``scara4_mass_matrix_single_vs_pinocchio``), timed in alternating pairs; ratio = Pinocchio's time /
  ours. Target: >= 0.5.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
import tempfile
from pathlib import Path

import numpy as np

from bench._timing import entry, paired_ratio

ROOT = Path(__file__).resolve().parent.parent
FAMILY = {"builder": "models.zhang:spec",
          "functions": ["lspb_drive_pid_rhs", "lspb_drive_pid_rhs_jac_x", "lspb_drive_pid_outputs",
                        "lspb_drive_pid_tracking_state", "mass_matrix", "fk", "ik"]}
SCRIPT = f"""
import json, time
t0 = time.perf_counter()
import scarapid, scarapid._runtime  # the package and its compiled core, as any use of it loads them
t1 = time.perf_counter()
rep = scarapid.build({FAMILY!r})
t2 = time.perf_counter()
print(json.dumps({{**rep, "import_s": t1 - t0, "call_s": t2 - t1}}))
"""


ARM_SCRIPT = """
import json, time
t0 = time.perf_counter()
import scarapid, scarapid.arms.compiled  # the package, its compiled core and the arms' loader
t1 = time.perf_counter()
arm = scarapid.load_arm("examples/arms/scara4.toml")
t2 = time.perf_counter()
print(json.dumps({**arm.build_report, "import_s": t1 - t0, "call_s": t2 - t1}))
"""


def _fresh(cache: str, script: str = SCRIPT) -> dict:
    env = {**os.environ, "SCARAPID_CACHE": cache}
    proc = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True, env=env, cwd=ROOT,
                          check=True)
    return json.loads(proc.stdout)


def scara4() -> dict:
    """The 4-axis SCARA loaded as data: its build, its load, and single points against Pinocchio."""
    import scarapid
    from scarapid.arms.check import pinocchio_model

    out = {}
    with tempfile.TemporaryDirectory(prefix="scarapid-bench-cache-") as cache:
        first = _fresh(cache, ARM_SCRIPT)
        assert first["built"], first
        out["scara4_build_s"] = entry(first["call_s"], None, "one core, empty cache (derive, compile, check)", 1,
                                      functions=len(first["functions"]), isa=first["isa"])
        loads = [_fresh(cache, ARM_SCRIPT) for _ in range(5)]
        assert not any(r["built"] for r in loads)
        out["scara4_load_s"] = entry(sorted(r["call_s"] for r in loads)[2], None,
                                     "a fresh process, from the cache (import scarapid beside it)", len(loads),
                                     import_s=sorted(r["import_s"] for r in loads)[2])
        os.environ["SCARAPID_CACHE"] = cache
        try:
            arm = scarapid.load_arm(ROOT / "examples" / "arms" / "scara4.toml")
        finally:
            del os.environ["SCARAPID_CACHE"]
    pin, model, _ = pinocchio_model(arm.chain)
    data = model.createData()
    rng = np.random.default_rng(3)
    q, qd, tau = rng.uniform(-1, 1, 4), rng.uniform(-1, 1, 4), rng.uniform(-1, 1, 4)
    np.testing.assert_allclose(arm.forward_dynamics(q, qd * 0, tau), pin.aba(model, data, q, qd * 0, tau), rtol=1e-10)
    for key, ours, theirs in (
        ("scara4_fd_single_vs_pinocchio", lambda: arm.forward_dynamics(q, qd, tau),
         lambda: pin.aba(model, data, q, qd, tau)),
        ("scara4_mass_matrix_single_vs_pinocchio", lambda: arm.mass_matrix(q), lambda: pin.crba(model, data, q)),
    ):
        ratio, t_ours, t_pin = paired_ratio(ours, theirs, pairs=15)
        out[key] = entry(t_ours, ratio, "pinocchio (aba / crba) from Python, one point (target >= 0.5)", 1,
                         baseline_s=t_pin)
    return out


def run() -> dict:
    out = {}
    with tempfile.TemporaryDirectory(prefix="scarapid-bench-cache-") as cache:
        first = _fresh(cache)
        assert first["built"], first
        out["runtime_build_s"] = entry(first["call_s"], None, "contract: <= 30 s, one core, empty cache", 1,
                                       functions=len(first["functions"]), isa=first["isa"],
                                       check_and_derive_included=True)
        loads = [_fresh(cache) for _ in range(5)]
        assert not any(r["built"] for r in loads)
        call = sorted(r["call_s"] for r in loads)[2]
        out["cache_load_s"] = entry(call, None, "contract: <= 0.2 s, a fresh process (import scarapid beside it)",
                                    len(loads), import_s=sorted(r["import_s"] for r in loads)[2])
    with tempfile.TemporaryDirectory(prefix="scarapid-bench-cache-") as cache:
        out.update(chain_vs_shipped(cache))
    out.update(scara4())
    return out


def _chain_scenario(directory: Path) -> Path:
    """The Zhang preset's scenario file with its arm written as a chain, ``[[arm.joints]]`` tables, in ``directory``."""
    import scarapid
    from scarapid import arms

    table = arms.to_table(arms.zhang_chain(scarapid.load_scenario("zhang").arm.params))
    lines = ["[arm]"] + [f"{k} = {json.dumps(v)}" for k, v in table.items() if k != "joints"]
    for j in table["joints"]:  # numbers, strings and lists of them: TOML reads JSON's spelling
        lines += ["", "[[arm.joints]]"] + [f"{k} = {json.dumps(v)}" for k, v in j.items()]
    preset = (ROOT / "src" / "scarapid" / "scenario" / "presets" / "zhang.toml").read_text()
    head, rest = preset.split("[arm]\n", 1)
    path = directory / "zhang-chain.toml"
    path.write_text(head + "\n".join(lines) + "\n\n" + rest[rest.index("[reference]"):])
    return path


def chain_vs_shipped(cache: str) -> dict:
    """``runtime_vs_shipped``: the preset on its arm as a TOML chain (built into ``cache``) against the shipped one."""
    import scarapid
    from scarapid.scenario.loops import on_demand

    os.environ["SCARAPID_CACHE"] = cache
    try:
        chain = scarapid.load_scenario(_chain_scenario(Path(cache))).plan
    finally:
        del os.environ["SCARAPID_CACHE"]
    assert chain.rhs.startswith("rt_"), chain.rhs
    pl = scarapid.load_scenario("zhang").plan
    n = 2000
    rng = np.random.default_rng(7)
    link, payload = rng.uniform(0.99, 1.01, n), rng.uniform(0.0, 3.0, n)  # L1 inside the path's workspace

    def batch(plan, length: str) -> np.ndarray:
        p = np.tile(plan.p, (n, 1))
        names = list(scarapid.signature(plan.rhs).params)
        p[:, names.index(length)] *= link
        p[:, names.index("mp_mean")] = payload
        return p

    p_ship, p_chain = batch(pl, "L1"), batch(chain, "j2_origin_x_m")  # the chain's L1: joint 2's origin

    def shipped():
        return scarapid.simulate_batch(pl.rhs, pl.timepts, pl.x0, p_ship, u=pl.u, breakpoints=pl.breaks,
                                       options=pl.options, n_threads=1)

    def runtime():
        return scarapid.simulate_batch(chain.rhs, chain.timepts, chain.x0, p_chain, u=chain.u,
                                       breakpoints=chain.breaks, options=chain.options, n_threads=1)

    a, b = runtime().x, shipped().x
    err = float(np.max(np.abs(a - b)))
    assert err < 1e-9 * float(np.max(np.abs(b))), err  # the same physics through another derivation: rounding
    ratio, t_rt, t_shipped = paired_ratio(runtime, shipped, pairs=9)
    report = on_demand(chain.rhs) or {}
    return {"runtime_vs_shipped": entry(
        t_rt, ratio, "the Zhang preset's arm as a TOML chain built at run time, against the shipped kernel of the "
        "preset's closed loop (contract >= 0.95)", n, baseline_s=t_shipped, isa=report.get("isa"),
        max_abs_state_difference=err)}


if __name__ == "__main__":
    print(json.dumps(run(), indent=2))
