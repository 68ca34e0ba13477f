"""Closed loops built on demand (scarapid.scenario.loops): the same numbers as the shipped loops, a cache
that later processes load, and errors that leave nothing behind.

A pair the wheel ships is forced through the on-demand path with ``SCARAPID_ON_DEMAND=1``: Zhang's LSPB
move with the drive-level PID (the ``zhang`` preset), whose family holds the continuous loops of both
formulations and the digital loop. Its runs must equal the shipped runs bit for bit (both are compiled
from the same generated expressions with the extension's flags). The suite builds two families, once per
session into the shared cache (tests/conftest.py): that loop family and the LSPB reference alone.
"""

from __future__ import annotations

import hashlib
import json
import multiprocessing
import os
import re
import subprocess
import sys
import textwrap
from pathlib import Path

import numpy as np
import pytest

import scarapid
from scarapid import _build
from scarapid.errors import ParameterError, ScarapidError
from scarapid.scenario import core, loops

pytestmark = [pytest.mark.slow, pytest.mark.codegen]

ROOT = Path(__file__).resolve().parent.parent
SHIPPED_RHS = "zhang_lspb_drive_pid_rhs"
DIGITAL = {"controller.sample_time_s": 0.001}
PAYLOADS = {"payload.mass_kg": [0.5, 1.5, 3.0]}


def _fresh() -> None:
    """Forget the resolved pieces that are cached by the scenario's parts, not by the kernel they ran."""
    from scarapid.sweeps import runner

    for f in (core._reference_at, core._start, core._error_lin, core._riccati, core._robust, runner._base):
        f.cache_clear()
    core._LAST.clear()


@pytest.fixture
def side(monkeypatch, shared_cache):
    """``side(on_demand)``: resolve the shipped loops (False) or build them on demand (True) from here on."""
    monkeypatch.setenv("SCARAPID_CACHE", str(shared_cache))

    def choose(on_demand: bool) -> None:
        if on_demand:
            monkeypatch.setenv(loops.ON_DEMAND, "1")
        else:
            monkeypatch.delenv(loops.ON_DEMAND, raising=False)
        _fresh()

    yield choose
    monkeypatch.delenv(loops.ON_DEMAND, raising=False)
    _fresh()


def _both(side, make):
    """``make()`` on the shipped loops, then on the loops built on demand."""
    side(False)
    shipped = make()
    side(True)
    return shipped, make()


def _env(cache: Path, **extra: str) -> dict[str, str]:
    return {**os.environ, "SCARAPID_CACHE": str(cache), "PYTHONPATH": os.pathsep.join(sys.path), **extra}


def _entries(cache: Path) -> list[Path]:
    return [p for p in cache.iterdir() if re.fullmatch(r"[0-9a-f]{64}", p.name)] if cache.exists() else []


# ---- resolution -------------------------------------------------------------------------------------
def test_a_shipped_loop_needs_no_compiler(monkeypatch, tmp_path):
    monkeypatch.setenv("CC", "/nonexistent")
    monkeypatch.setenv("SCARAPID_CACHE", str(tmp_path / "cache"))
    monkeypatch.delenv(loops.ON_DEMAND, raising=False)
    _fresh()
    sc = scarapid.load_scenario("zhang")
    assert sc.plan.rhs == SHIPPED_RHS and loops.on_demand(sc.plan.rhs) is None
    assert loops.reference_function("zhang", "lspb") == "zhang_lspb_reference"
    assert loops.code_digest(SHIPPED_RHS) == _build.DIGEST
    assert not (tmp_path / "cache").exists()


def test_the_family_holds_the_pairs_loops_and_nothing_else(side):
    side(True)
    rhs = scarapid.load_scenario("zhang").plan.rhs
    rep = loops.on_demand(rhs)
    assert rep is not None and re.fullmatch(r"rt_[0-9a-f]{12}_lspb_drive_pid_rhs", rhs)
    prefix = rhs.removesuffix("_lspb_drive_pid_rhs")
    assert prefix == "rt_" + rep["cache_key"][:12]
    # exactly the shipped pair's functions (both formulations, the digital loop, the reference), renamed
    shipped = {n for n in _build.manifest()["models"]["zhang"]["functions"]
               if n.startswith("zhang_lspb_drive_pid_") or n == "zhang_lspb_reference"}
    assert len(shipped) == 14
    assert set(rep["functions"]) == {prefix + n.removeprefix("zhang") for n in shipped}
    for layout, key in (("joint", ("zhang", "lspb", "drive_pid", "I", False)),
                        ("joint_accel", ("zhang", "lspb", "drive_pid", "II", False)),
                        ("digital", ("zhang", "lspb", "drive_pid", "I", True))):
        got, want = loops.closed_loop_entry(loops.closed_loop(key)), loops.closed_loop_entry(loops.closed_loops()[key])
        assert got["state"] == layout == want["state"] and got["state_names"] == want["state_names"]
        assert {k: v.replace(prefix, "zhang") if isinstance(v, str) else v for k, v in got.items()} == want
    assert loops.code_digest(rhs) == f"{_build.DIGEST}+{rep['cache_key']}"
    # the reference, from the loop's family (loaded before: no family of its own): the shipped kernel's
    # values at 200 times, bit for bit
    ref = loops.reference_function("zhang", "lspb")
    assert ref == f"{prefix}_lspb_reference"
    sc = scarapid.load_scenario("zhang")
    p = sc.plan.p
    names = list(scarapid.signature(rhs).params)
    p_ref = np.array([[p[names.index(n)] for n in scarapid.signature(ref).params]])
    t = np.linspace(-0.1, 1.1 * sc.t_end, 200).reshape(-1, 1)
    for got, want in zip(scarapid.evaluate(ref, t, p_ref), scarapid.evaluate("zhang_lspb_reference", t, p_ref)):
        np.testing.assert_array_equal(got, want)


# ---- the same numbers -------------------------------------------------------------------------------
@pytest.mark.parametrize("overrides", [{}, {"controller.formulation": "II"}, DIGITAL],
                         ids=["continuous", "formulation-II", "digital"])
def test_a_run_equals_the_shipped_run_bit_for_bit(side, overrides):
    shipped, built = _both(side, lambda: scarapid.load_scenario("zhang", overrides).run())
    assert shipped.rhs.startswith("zhang_") and built.rhs.startswith("rt_")
    assert built.rhs.removeprefix(built.rhs.split("_lspb_")[0]) == shipped.rhs.removeprefix("zhang")
    np.testing.assert_array_equal(built.x, shipped.x)
    np.testing.assert_array_equal(built.tau, shipped.tau)
    assert built.metrics == shipped.metrics and built.stats == shipped.stats
    assert built.state_names == shipped.state_names


def test_run_batch_of_three_payloads_equals_the_shipped_batch(side):
    shipped, built = _both(side, lambda: scarapid.run_batch(scarapid.load_scenario("zhang", DIGITAL), PAYLOADS,
                                                            n_threads=2))
    assert len(built.results) == 3 and not built.failures and not shipped.failures
    for b, s in zip(built.results, shipped.results):
        assert b.rhs.startswith("rt_")
        np.testing.assert_array_equal(b.x, s.x)
        assert b.metrics == s.metrics
    assert shipped.results[0].metrics != shipped.results[2].metrics  # the payloads made a difference


def test_the_linearisation_equals_the_shipped_one(side):
    pytest.importorskip("control")
    shipped, built = _both(side, lambda: scarapid.load_scenario("zhang").linearize([0.1, 0.4]))
    for b, s in zip(built, shipped):
        for m in "ABCD":
            np.testing.assert_array_equal(getattr(b, m), getattr(s, m))


# ---- other processes ----------------------------------------------------------------------------------
LOAD_SCRIPT = textwrap.dedent("""
    import hashlib, json, sys
    sys.modules["casadi"] = None  # a load from the cache derives nothing
    import scarapid
    from scarapid.scenario import loops
    res = scarapid.load_scenario("zhang").run()
    print(json.dumps({"rhs": res.rhs, "reports": loops._REPORTS, "x": hashlib.sha256(res.x.tobytes()).hexdigest()}))
""")


def test_a_new_process_loads_the_families_from_the_cache(side, shared_cache):
    side(False)
    shipped = scarapid.load_scenario("zhang").run()
    side(True)
    rhs = scarapid.load_scenario("zhang").plan.rhs  # built here, or by another test or worker before
    proc = subprocess.run([sys.executable, "-c", LOAD_SCRIPT], capture_output=True, text=True, cwd=ROOT,
                          env=_env(shared_cache, **{loops.ON_DEMAND: "1"}), timeout=300)
    assert proc.returncode == 0, proc.stderr
    out = json.loads(proc.stdout)
    assert out["rhs"] == rhs and len(out["reports"]) == 1  # the loop's family, which holds the reference too
    assert all(r["built"] is False and r["build_s"] == 0.0 for r in out["reports"].values())
    assert out["x"] == hashlib.sha256(shipped.x.tobytes()).hexdigest()
    cli = subprocess.run([sys.executable, "-m", "scarapid.cli", "build", "--preset", "zhang", "--json"],
                         capture_output=True, text=True, cwd=ROOT, env=_env(shared_cache, **{loops.ON_DEMAND: "1"}),
                         timeout=300)
    assert cli.returncode == 0, cli.stderr
    rep = json.loads(cli.stdout)
    assert rep["built"] is False and rep["cache_key"] == loops.on_demand(rhs)["cache_key"]
    assert rhs in rep["functions"]


def test_a_pickled_scenario_resolves_its_loop_in_a_spawned_worker(side):
    side(True)
    sc = scarapid.load_scenario("zhang", DIGITAL)
    here = sc.run()
    with multiprocessing.get_context("spawn").Pool(1) as pool:  # a fresh interpreter: the scenario crosses by pickle
        there = pool.apply(scarapid.Scenario.run, (sc,))
        report = pool.apply(loops.on_demand, (there.rhs,))
    assert there.rhs == here.rhs and report is not None and report["built"] is False
    np.testing.assert_array_equal(there.x, here.x)


def test_a_sweep_chunk_checks_the_identity_of_the_loop_built_on_demand(side):
    from scarapid.sweeps.layout import layout
    from scarapid.sweeps.runner import _probe, run_chunk
    from scarapid.sweeps.spec import read_spec

    axis = [{"key": k, "values": v} for k, v in PAYLOADS.items()]

    def chunk():
        s = read_spec({"scenario": "zhang", "axis": axis})
        base = json.dumps(s.base.to_mapping(), sort_keys=True)
        table, _ = run_chunk(base, 0, s.rows(0, s.n_runs), layout(s, _probe(s)), 1, s.code_digest)
        return s, base, table

    (s0, _, shipped), (s1, base, built) = _both(side, chunk)
    assert s0.code_digest == _build.DIGEST
    assert s1.code_digest == f"{_build.DIGEST}+{loops.on_demand(s1.base.plan.rhs)['cache_key']}"
    assert s1.scenario_digest != s0.scenario_digest
    assert built.column_names == shipped.column_names
    for name in ("e_tf_mm", "J_mm2", "max_e_mm"):
        assert built.column(name).to_pylist() == shipped.column(name).to_pylist()
    s = read_spec({"scenario": "zhang", "axis": [{"key": "payload.mass_kg", "values": [1.0]}]})
    with pytest.raises(ScarapidError, match=r"this worker runs the closed loop with compiled code \w{12}\.\.\.\+"):
        run_chunk(base, 0, s.rows(0, 1), layout(s, _probe(s)), 1, _build.DIGEST)  # a client with the shipped loop


# ---- refusals and errors ------------------------------------------------------------------------------
def test_the_export_refuses_a_loop_built_on_demand(side):
    from scarapid.export import export_controller

    side(True)
    sc = scarapid.load_scenario("zhang", DIGITAL)
    with pytest.raises(ParameterError, match=r"\[reference\] kind = 'lspb' with \[controller\] kind = 'drive_pid': "
                       r"the C99 export packages the controller step generated ahead of time .*SCARAPID_ON_DEMAND"):
        export_controller(sc, measure=False)


def test_a_kind_codegen_does_not_define_is_a_parameter_error(side, shared_cache):
    side(True)
    before = sorted(p.name for p in _entries(shared_cache))
    with pytest.raises(ParameterError, match=r"no reference 'nope' or controller 'pid'; references: lspb, sinusoid"):
        loops.closed_loop(("zhang", "nope", "pid", None, False))
    assert sorted(p.name for p in _entries(shared_cache)) == before


NO_TOOLS_SCRIPT = textwrap.dedent("""
    import json, os, sys
    import scarapid
    from scarapid import _build
    from scarapid.scenario import loops
    from scarapid.errors import BuildError, MissingDependencyError
    out = {}
    for attempt in ("first", "again"):  # a failed build leaves nothing half-loaded: the second fails alike
        try:
            scarapid.load_scenario("zhang")
        except BuildError as exc:
            out[attempt] = str(exc)
    os.environ.pop("CC")
    sys.modules["casadi"] = None  # as uninstalled
    try:
        scarapid.load_scenario("zhang")
    except MissingDependencyError as exc:
        out["casadi"] = str(exc)
    out["families"], out["reports"] = _build.families_loaded(), loops._REPORTS
    print(json.dumps(out))
""")


def test_no_compiler_or_no_casadi_builds_nothing_and_says_what_to_install(tmp_path):
    cache = tmp_path / "cache"
    proc = subprocess.run([sys.executable, "-c", NO_TOOLS_SCRIPT], capture_output=True, text=True, cwd=ROOT,
                          env=_env(cache, CC="/nonexistent", **{loops.ON_DEMAND: "1"}), timeout=300)
    assert proc.returncode == 0, proc.stderr
    out = json.loads(proc.stdout)
    assert "'/nonexistent' from CC was not found; set CC to a C++ compiler" in out["first"]
    assert out["again"] == out["first"]
    assert "scarapid[codegen]" in out["casadi"]
    assert out["families"] == 0 and out["reports"] == {}
    assert _entries(cache) == [] and not list(cache.glob(".*.tmp-*"))
