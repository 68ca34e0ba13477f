"""Families compiled on demand (scarapid._runtime): the same numbers as the shipped build, and a cache that
never hands out a module it did not check.

The Zhang arm's derivation under another prefix is the family: each of its functions must give what the
shipped ``zhang_*`` function gives on the same inputs, through the same entry points (``evaluate``,
``simulate``, ``simulate_batch``), bit for bit on the scalar table and on the SIMD one (both are compiled
with the extension's flags from the same sources). One family is built per session into a temporary
``SCARAPID_CACHE``; the tests of the cache's behaviour (two builders, a killed build, a damaged entry, no
compiler, no CasADi) build a one-function family in fresh cache directories, in separate processes. The
check's sampling is tested without compiling, against the shipped kernels (the same code): its points lie
inside the reference's physical domain, outside which the closed loops are rounding noise.
"""

from __future__ import annotations

import json
import os
import re
import signal
import subprocess
import sys
import textwrap
import time
from pathlib import Path

import numpy as np
import pytest

import scarapid
from scarapid import _runtime
from scarapid.errors import BuildError, MissingDependencyError
from tests.samplers import sampler_for

pytestmark = [pytest.mark.slow, pytest.mark.codegen]

ROOT = Path(__file__).resolve().parent.parent
#: the functions of the session's family: arm kernels and the closed loops of three example scenarios
FUNCTIONS = ("mass_matrix", "forward_dynamics", "rhs", "fk", "ik", "lspb_drive_pid_rhs", "lspb_drive_pid_outputs",
             "lspb_ctc_rhs", "lspb_pid_digital_rhs", "lspb_pid_digital_jump")
FAMILY = _runtime.Family("models.zhang:spec", functions=FUNCTIONS)
#: the family of the cache tests: one small function (its build is dominated by the engine's templates)
TINY = {"builder": "models.zhang:spec", "functions": ["mass_matrix"]}


@pytest.fixture(scope="session")
def family(tmp_path_factory):
    """The session's family, built into a temporary cache: (report, cache directory)."""
    cache = tmp_path_factory.mktemp("scarapid-cache")
    with pytest.MonkeyPatch.context() as mp:
        mp.setenv("SCARAPID_CACHE", str(cache))
        rep = scarapid.build(FAMILY)
    return rep, cache


def _prefix(rep) -> str:
    return "rt_" + rep["cache_key"][:12]


def _env(cache: Path, **extra: str) -> dict[str, str]:
    env = {**os.environ, "SCARAPID_CACHE": str(cache), "PYTHONPATH": os.pathsep.join(sys.path), **extra}
    return env


BUILD_SCRIPT = textwrap.dedent(f"""
    import json, scarapid
    print(json.dumps(scarapid.build({TINY!r})))
""")


def _build_in_process(cache: Path, **env: str) -> subprocess.CompletedProcess[str]:
    return subprocess.run([sys.executable, "-c", BUILD_SCRIPT], capture_output=True, text=True, env=_env(cache, **env),
                          cwd=ROOT, timeout=600)


def _entries(cache: Path) -> list[Path]:
    return [p for p in cache.iterdir() if re.fullmatch(r"[0-9a-f]{64}", p.name)] if cache.exists() else []


# ---- the same numbers -------------------------------------------------------------------------------
def test_report_names_the_key_the_functions_and_the_table(family):
    rep, cache = family
    assert set(rep) == {"cache_key", "built", "build_s", "functions", "isa"}
    assert rep["built"] is True and 0 < rep["build_s"] < 600
    assert re.fullmatch(r"[0-9a-f]{64}", rep["cache_key"])
    assert sorted(rep["functions"]) == sorted(f"{_prefix(rep)}_{n}" for n in FUNCTIONS)  # in derivation order
    assert rep["isa"] == scarapid._build.core.isas()[-1]
    assert [p.name for p in _entries(cache)] == [rep["cache_key"]]
    again = scarapid.build(FAMILY)  # loaded in this process already
    assert again["built"] is False and again["cache_key"] == rep["cache_key"]


@pytest.mark.parametrize("name", FUNCTIONS)
def test_evaluate_equals_the_shipped_kernel_bit_for_bit(family, name, rng):
    rep, _ = family
    rt, shipped = f"{_prefix(rep)}_{name}", f"zhang_{name}"
    sig = scarapid.signature(shipped)
    assert scarapid.signature(rt).inputs == sig.inputs and scarapid.signature(rt).params == sig.params
    inputs = sampler_for(sig)(rng, sig, 300)
    want = scarapid.evaluate(shipped, *inputs)
    got = scarapid.evaluate(rt, *inputs)  # a batch: the SIMD table
    for w, g in zip(want, got):
        np.testing.assert_array_equal(g, w)
    for i in range(0, 300, 37):  # one point at a time: the scalar table
        one = [a[i] for a in inputs]
        for w, g in zip(scarapid.evaluate(shipped, *one), scarapid.evaluate(rt, *one)):
            np.testing.assert_array_equal(g, w)


def test_each_table_was_checked_and_is_reachable(family):
    rep, _ = family
    core = scarapid._build.core
    name = f"{_prefix(rep)}_mass_matrix"
    sig = scarapid.signature(name)
    names = ([n for n, _ in sig.inputs], [n for n, _ in sig.outputs])
    args = (np.array([[0.3, 1.1]] * 9), np.array([scarapid.model("zhang").p[0]]))
    for table in ("scalar", rep["isa"]):
        (m,) = core.evaluate(name, args, *names, None, 1, table)
        np.testing.assert_array_equal(m, scarapid.evaluate("zhang_mass_matrix", *args)[0])
    other = next((i for i in core.isas() if i not in ("scalar", rep["isa"])), None)
    if other is not None:  # a table the module was not built with is refused, not substituted
        with pytest.raises(scarapid.ParameterError, match=f"has no {other} table"):
            core.evaluate(name, args, *names, None, 1, other)


def test_simulate_equals_the_shipped_build_for_every_method(family):
    rep, _ = family
    arm = scarapid.model("zhang", C1=0.2, C2=0.1, g_plane=9.81)
    t = np.linspace(0.0, 0.5, 51)
    x0, tau = np.array([0.3, 1.0, 0.5, -0.4]), np.array([1.5, -0.7])
    for method, opts in (("rk4", {"dt": 1e-3}), ("ab4", {"dt": 1e-3}), ("dopri5", {}), ("rodas4", {})):
        want = scarapid.simulate("zhang_rhs", t, x0, arm, u=tau, method=method, **opts)
        got = scarapid.simulate(f"{_prefix(rep)}_rhs", t, x0, arm, u=tau, method=method, **opts)
        np.testing.assert_array_equal(got.x, want.x, err_msg=method)


@pytest.mark.parametrize("source", ["zhang", "examples/computed_torque_on_zhang_move.toml",
                                    "examples/digital_pid_on_zhang_move.toml"])
def test_simulate_batch_of_a_scenario_equals_the_shipped_build(family, source):
    """A scenario's closed loop, 64 payload variations as one batch (lockstep SIMD lanes, a jump map)."""
    rep, _ = family
    sc = scarapid.load_scenario(str(ROOT / source) if source.endswith(".toml") else source)
    pl = sc.plan
    p = np.tile(pl.p, (64, 1))
    names = list(scarapid.signature(pl.rhs).params)
    p[:, names.index("L1")] *= np.linspace(0.99, 1.01, 64)  # each run its own arm and payload
    p[:, names.index("mp_mean")] *= np.linspace(0.5, 1.5, 64)
    jump = "zhang_lspb_pid_digital_jump" if "digital" in pl.rhs else None
    kw = {"u": pl.u, "breakpoints": pl.breaks, "options": pl.options}
    want = scarapid.simulate_batch(pl.rhs, pl.timepts, pl.x0, p, jump=jump, **kw)
    rt = _prefix(rep) + pl.rhs.removeprefix("zhang")
    got = scarapid.simulate_batch(rt, pl.timepts, pl.x0, p, jump=jump and _prefix(rep) + jump[5:], **kw)
    assert np.all(want.status == 0)
    np.testing.assert_array_equal(got.x, want.x)
    np.testing.assert_array_equal(got.stats, want.stats)  # steps, rejections, evaluations


def test_a_jump_map_of_another_module_is_refused(family):
    rep, _ = family
    pl = scarapid.load_scenario(str(ROOT / "examples/digital_pid_on_zhang_move.toml")).plan
    with pytest.raises(scarapid.ParameterError, match=f"its jump map is '{_prefix(rep)}_lspb_pid_digital_jump'"):
        scarapid.simulate_batch(f"{_prefix(rep)}_lspb_pid_digital_rhs", pl.timepts, pl.x0, pl.p[None], u=pl.u,
                                breakpoints=pl.breaks, options=pl.options, jump="zhang_lspb_pid_digital_jump")


# ---- the cache -------------------------------------------------------------------------------------
def test_a_fresh_process_loads_the_entry_without_building(family):
    rep, cache = family
    script = textwrap.dedent(f"""
        import json, time, numpy as np, scarapid
        t0 = time.perf_counter()
        rep = scarapid.build({FAMILY.to_dict()!r})
        load_s = time.perf_counter() - t0
        import sys
        m = scarapid.evaluate(rep["functions"][0], np.array([[0.3, 1.1]]), scarapid.model("zhang").p)[0]
        print(json.dumps({{**rep, "load_s": load_s, "casadi": "casadi" in sys.modules, "m": m.tolist()}}))
    """)
    proc = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True, env=_env(cache), cwd=ROOT,
                          timeout=300)
    assert proc.returncode == 0, proc.stderr
    out = json.loads(proc.stdout)
    assert out["built"] is False and out["build_s"] == 0.0 and out["cache_key"] == rep["cache_key"]
    assert out["casadi"] is False  # a load needs no derivation
    assert out["load_s"] < 2.0  # (the benchmark cache_load_s measures it; the contract is 0.2 s)
    want = scarapid.evaluate("zhang_mass_matrix", np.array([[0.3, 1.1]]), scarapid.model("zhang").p)[0]
    np.testing.assert_array_equal(np.array(out["m"]), want)


def test_two_processes_that_need_one_key_build_it_once(tmp_path):
    cache = tmp_path / "cache"
    procs = [subprocess.Popen([sys.executable, "-c", BUILD_SCRIPT], stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                              text=True, env=_env(cache), cwd=ROOT) for _ in range(2)]
    outs = []
    for p in procs:
        stdout, stderr = p.communicate(timeout=600)
        assert p.returncode == 0, stderr
        outs.append(json.loads(stdout))
    assert sorted(o["built"] for o in outs) == [False, True]
    assert outs[0]["cache_key"] == outs[1]["cache_key"]
    assert [e.name for e in _entries(cache)] == [outs[0]["cache_key"]]
    assert not list(cache.glob(".*.tmp-*"))


def test_an_interrupted_build_leaves_no_entry(tmp_path):
    """SIGKILL while the compiler runs: no entry; the next build cleans up and builds."""
    cache = tmp_path / "cache"
    proc = subprocess.Popen([sys.executable, "-c", BUILD_SCRIPT], stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                            env=_env(cache), cwd=ROOT, start_new_session=True)
    deadline = time.monotonic() + 300
    while not list(cache.glob(".*.tmp-*/build/family_lanes.hpp")):  # the compiler has its sources
        assert proc.poll() is None, proc.stderr.read() if proc.stderr else ""
        assert time.monotonic() < deadline, "the build never started compiling"
        time.sleep(0.05)
    time.sleep(0.5)
    os.killpg(proc.pid, signal.SIGKILL)  # the builder and its compiler
    proc.wait()
    proc.stdout.close(), proc.stderr.close()
    assert _entries(cache) == [] and _runtime_list(cache) == []
    again = _build_in_process(cache)
    assert again.returncode == 0, again.stderr
    assert json.loads(again.stdout)["built"] is True
    assert len(_entries(cache)) == 1 and not list(cache.glob(".*.tmp-*"))


def _runtime_list(cache: Path):
    with pytest.MonkeyPatch.context() as mp:
        mp.setenv("SCARAPID_CACHE", str(cache))
        return _runtime.cache_list()


def test_a_damaged_entry_is_rebuilt_never_used(family, tmp_path):
    rep, cache = family
    copy = tmp_path / "cache"
    src = cache / rep["cache_key"]
    (copy / rep["cache_key"]).mkdir(parents=True)
    for f in src.iterdir():
        (copy / rep["cache_key"] / f.name).write_bytes(f.read_bytes())
    entry = copy / rep["cache_key"]
    so = entry / f"{_prefix(rep)}.so"
    assert _runtime._read_entry(entry) is not None
    data = bytearray(so.read_bytes())
    data[len(data) // 2] ^= 0xFF  # one byte edited: the hash differs
    so.write_bytes(bytes(data))
    assert _runtime._read_entry(entry) is None
    so.write_bytes(bytes(data[: len(data) // 3]))  # truncated
    assert _runtime._read_entry(entry) is None
    record = json.loads((entry / "entry.json").read_text())
    (entry / "entry.json").write_text(json.dumps({**record, "isa": "scalar"}))  # the record edited
    assert _runtime._read_entry(entry) is None
    (entry / "entry.json").write_text("{")  # truncated record
    assert _runtime._read_entry(entry) is None
    assert [e["intact"] for e in _runtime_list(copy)] == [False]
    # and a build in a fresh process rebuilds it (the tiny family, in its own damaged entry)
    first = _build_in_process(copy)
    assert first.returncode == 0, first.stderr
    key = json.loads(first.stdout)["cache_key"]
    tiny_so = next((copy / key).glob("*.so"))
    tiny_so.write_bytes(tiny_so.read_bytes()[:1000])
    second = _build_in_process(copy)
    assert second.returncode == 0, second.stderr
    assert json.loads(second.stdout)["built"] is True
    assert _runtime._read_entry(copy / key) is not None


def test_a_module_that_disagrees_with_casadi_is_not_cached(tmp_path, monkeypatch):
    """The check is real: against a CasADi that is 1e-9 relative off (1000 tolerances), the build fails."""
    monkeypatch.setenv("SCARAPID_CACHE", str(tmp_path / "cache"))
    reference = _runtime._reference
    monkeypatch.setattr(_runtime, "_reference", lambda f, inputs: [r * (1 + 1e-9) for r in reference(f, inputs)])
    with pytest.raises(BuildError, match="disagrees with CasADi: rt_\\w+_fk .* times the tolerance .* cached"):
        scarapid.build({"builder": "models.zhang:spec", "functions": ["fk"]})
    assert _entries(tmp_path / "cache") == [] and not list((tmp_path / "cache").glob(".*.tmp-*"))
    prefix = "rt_" + _runtime.cache_key(_runtime.Family("models.zhang:spec", functions=("fk",)))[:12]
    assert f"{prefix}_fk" not in scarapid.signatures()  # neither visible by signature nor by name
    assert f"{prefix}_fk" not in {name for name, *_ in scarapid._build.core.functions()}


def test_a_move_out_of_the_domain_matches_no_value_and_warns_nothing():
    """The check's search beside a disagreeing point: where CasADi is not finite there (an unreachable tip of a
    closed loop's outputs), the point matches nothing, and no NaN comparison warns (warnings are errors here)."""
    import casadi as ca

    x = ca.SX.sym("x")
    f = ca.Function("f", [x], [ca.if_else(x > 1, ca.inf, x)])  # finite at 1, infinite just above it
    at = [np.array([[1.0]])]
    rng = np.random.default_rng(0)
    assert not _runtime._at_a_jump(rng, f, at, [np.array([[5.0]])]).any()  # a wrong value: nothing nearby
    assert _runtime._at_a_jump(rng, f, at, [np.array([[1.0 - 1e-15]])]).all()  # the value just below 1


def test_no_compiler_names_cc(tmp_path, monkeypatch):
    monkeypatch.setenv("SCARAPID_CACHE", str(tmp_path / "cache"))
    monkeypatch.setenv("CC", "/nonexistent")
    with pytest.raises(BuildError, match=r"'/nonexistent' from CC was not found; set CC"):
        scarapid.build(TINY)
    assert _entries(tmp_path / "cache") == []


def test_a_failed_compile_shows_the_compilers_last_lines(tmp_path, monkeypatch):
    fake = tmp_path / "fakecc"
    fake.write_text("#!/bin/sh\nif [ \"$1\" = --version ]; then echo fakecc 1.0; exit 0; fi\n"
                    "for i in 1 2 3 4 5 6 7 8 9 10 11 12 13 14 15 16 17 18 19 20 21 22 23 24 25 26 27 28 29 30; do "
                    "echo \"fakecc: error line $i\" >&2; done\nexit 1\n")
    fake.chmod(0o755)
    monkeypatch.setenv("SCARAPID_CACHE", str(tmp_path / "cache"))
    monkeypatch.setenv("CC", str(fake))
    with pytest.raises(BuildError) as err:
        scarapid.build(TINY)
    msg = str(err.value)
    assert "compiling the scalar table failed (exit 1)" in msg
    assert "fakecc: error line 30" in msg and "fakecc: error line 6\n" in msg and "error line 5\n" not in msg
    assert _entries(tmp_path / "cache") == [] and not list((tmp_path / "cache").glob(".*.tmp-*"))


def test_no_casadi_names_the_codegen_extra(tmp_path):
    script = "import sys; sys.modules['casadi'] = None\n" + BUILD_SCRIPT  # import casadi fails, as uninstalled
    proc = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True, env=_env(tmp_path),
                          cwd=ROOT, timeout=300)
    assert proc.returncode != 0
    assert "MissingDependencyError" in proc.stderr and "scarapid[codegen]" in proc.stderr
    assert _entries(tmp_path) == []
    with pytest.raises(MissingDependencyError, match="codegen"):  # the same in this process
        with pytest.MonkeyPatch.context() as mp:
            mp.setenv("SCARAPID_CACHE", str(tmp_path))
            mp.setitem(sys.modules, "casadi", None)
            scarapid.build(TINY)


def test_bad_family_arguments_name_the_key():
    with pytest.raises(scarapid.ParameterError, match="builder must be 'module:function'"):
        _runtime.Family("zhang")
    with pytest.raises(scarapid.ParameterError, match=r"unknown key\(s\) \['option'\]"):
        _runtime.Family.from_mapping({"builder": "models.zhang:spec", "option": {}})
    with pytest.raises(scarapid.ParameterError, match="functions must be a list"):
        _runtime.Family("models.zhang:spec", functions="rhs")


def test_an_unknown_function_of_the_family_is_refused(tmp_path, monkeypatch):
    monkeypatch.setenv("SCARAPID_CACHE", str(tmp_path))
    with pytest.raises(scarapid.ParameterError, match=r"no function\(s\) \['mass_matrx'\]; it derives .*mass_matrix"):
        scarapid.build({"builder": "models.zhang:spec", "functions": ["mass_matrx"]})
    assert _entries(tmp_path) == []


def test_cache_dir_follows_scarapid_cache_then_xdg(tmp_path, monkeypatch):
    monkeypatch.setenv("SCARAPID_CACHE", str(tmp_path / "here"))
    assert _runtime.cache_dir() == tmp_path / "here"
    monkeypatch.delenv("SCARAPID_CACHE")
    if sys.platform.startswith("linux"):
        monkeypatch.setenv("XDG_CACHE_HOME", str(tmp_path / "xdg"))
        assert _runtime.cache_dir() == tmp_path / "xdg" / "scarapid"
        monkeypatch.setenv("XDG_CACHE_HOME", "relative/ignored")
        assert _runtime.cache_dir() == Path.home() / ".cache" / "scarapid"


# ---- the command line -------------------------------------------------------------------------------
def _cli(*args: str, cache: Path) -> subprocess.CompletedProcess[str]:
    return subprocess.run([sys.executable, "-m", "scarapid.cli", *args], capture_output=True, text=True,
                          env=_env(cache), cwd=ROOT, timeout=300)


def test_cli_build_a_preset_reports_it_shipped(tmp_path):
    proc = _cli("build", "--preset", "zhang", "--json", cache=tmp_path)
    assert proc.returncode == 0, proc.stderr
    out = json.loads(proc.stdout)
    assert out["built"] is False and out["cache_key"] is None and out["build_s"] == 0.0
    assert set(out["functions"]) == set(scarapid.manifest()["models"]["zhang"]["functions"])
    assert out["isa"] == scarapid._build.core.isa()
    assert _entries(tmp_path) == []


def test_cli_build_a_family_file_and_the_cache_commands(family, tmp_path):
    rep, cache = family
    f = tmp_path / "family.toml"
    f.write_text('[family]\nbuilder = "models.zhang:spec"\nfunctions = [' + ", ".join(f'"{n}"' for n in FUNCTIONS)
                 + "]\n")
    proc = _cli("build", str(f), "--json", cache=cache)
    assert proc.returncode == 0, proc.stderr
    assert json.loads(proc.stdout) == {**rep, "built": False, "build_s": 0.0}
    listed = json.loads(_cli("cache", "list", "--json", cache=cache).stdout)
    assert listed["cache_dir"] == str(cache)
    (e,) = listed["entries"]
    assert e["cache_key"] == rep["cache_key"] and e["intact"] and e["functions"] == len(FUNCTIONS)
    text = _cli("cache", "list", cache=cache).stdout
    assert rep["cache_key"] in text and "models.zhang:spec" in text
    # clearing a copy (the session's entry stays for the other tests)
    copy = tmp_path / "copy"
    (copy / rep["cache_key"]).mkdir(parents=True)
    for p in (cache / rep["cache_key"]).iterdir():
        (copy / rep["cache_key"] / p.name).write_bytes(p.read_bytes())
    (copy / f".{'0' * 64}.tmp-x").mkdir()  # a leftover of a killed build
    cleared = json.loads(_cli("cache", "clear", "--json", cache=copy).stdout)
    assert cleared == {"cache_dir": str(copy), "removed": 1}
    assert list(copy.iterdir()) == []


# ---- the check's points: inside the physical domain -----------------------------------------------------
@pytest.fixture(scope="module")
def lspb_pid():
    """The derivation of Zhang's LSPB PID loop under the shipped names: the shipped kernels are its code."""
    from codegen.derive import derive
    from codegen.models import zhang

    spec = zhang.spec("zhang", loops=[["lspb", "pid"]])
    return spec, derive(spec)


def _move_params(names, **change):
    """A closed loop's parameters from the example PID move on Zhang's arm, some changed."""
    prm = {**scarapid.load_scenario(str(ROOT / "examples/digital_pid_on_zhang_move.toml")).params(), **change}
    return np.array([[prm[n] for n in names]])


def test_out_of_reach_the_tracking_state_is_rounding_noise_and_outside_the_domain(lspb_pid):
    """Why the check failed: beyond the reach the inverse kinematics clamps to the stretched arm, whose
    Jacobian is singular; the exact-tracking state is then ~1e44 or not finite, and another value when the
    inputs move by 1e-15. The reference's domain says so (< 0); on the example's own move it is > 0 and the
    state stable."""
    _, d = lspb_pid
    g = d["zhang_lspb_pid_tracking_state"]
    u = np.zeros((2, 1))

    def at(p, t):
        x = np.asarray(g.function(t, u, p.T)).ravel()
        moved = np.asarray(g.function(t * (1 + 1e-15), u, p.T * (1 + 1e-15))).ravel()
        return x, moved, float(g.domain(t, u, p.T))

    for t in (0.2, 0.5, 0.8):  # s, along the example's 1 s move, at most 0.54 m from the base with 0.55 m of reach
        x, moved, margin = at(_move_params(g.params), np.array([[t]]))
        assert margin > 0 and np.max(np.abs(moved - x)) <= 1e-13 * np.max(np.abs(x)) and np.max(np.abs(x)) < 1e3
    noisy = 0
    for x_f in (0.7, 0.9, 1.2):  # m: the same move to a point out of reach
        for t in (0.5, 0.7, 0.9):
            x, moved, margin = at(_move_params(g.params, x_f=x_f), np.array([[t]]))
            assert margin < 0 and (not np.all(np.isfinite(x)) or np.max(np.abs(x)) > 1e30)
            noisy += not np.array_equal(x, moved, equal_nan=True)
    assert noisy >= 3


def test_the_checks_points_lie_inside_the_domain_and_the_loop_passes(lspb_pid):
    spec, d = lspb_pid
    decl = {p.name: p for p in (*spec.params, *spec.extra_params)}
    nominal = dict(next(iter(spec.presets.values())))
    ref = d["zhang_lspb_reference"]

    def inside(inputs, params):
        """Reachable with the elbow 8 degrees or more from straight or folded, and t_b <= t_f / 2 (NumPy)."""
        t, p = inputs[0], inputs[-1]
        col = {n: p[:, i] for i, n in enumerate(params)}
        P = np.asarray(ref.function.map(t.shape[0])(t.T, np.array([col[n] for n in ref.params]))[0]).T
        c = (np.sum(P**2, axis=1) - col["L1"] ** 2 - col["L2"] ** 2) / (2 * col["L1"] * col["L2"])
        return (np.abs(c) <= 0.99) & (col["t_b"] <= col["t_f"] / 2)

    g = d["zhang_lspb_pid_tracking_state"]
    rng = np.random.default_rng(3)
    old, _ = _runtime._finite_points(rng, g.function, g.params, decl, nominal, "old", 400)  # no domain, as before
    new, _ = _runtime._finite_points(rng, g.function, g.params, decl, nominal, "new", 400, g.domain)
    assert np.mean(inside(old, g.params)) < 0.2  # most points the old check drew were outside
    assert np.all(inside(new, g.params)) and new[0].shape[0] == 400
    # the family that failed (its functions in derivation order), against the shipped kernels of the same code
    kept = {n: d[n] for n in ("zhang_lspb_reference", "zhang_lspb_pid_rhs", "zhang_lspb_pid_outputs",
                              "zhang_lspb_pid_tracking_state")}
    worst, left_out = _runtime._check(spec, kept, {}, ["scalar", scarapid._build.core.isas()[-1]])
    assert worst < 1.0 and left_out == 0


def test_an_ill_conditioned_point_is_told_from_a_wrong_kernel():
    """CasADi's own value moves beyond the tolerance when the inputs move by 1e-15: a - b with a ~ b."""
    import casadi as ca

    a, b = ca.SX.sym("a"), ca.SX.sym("b")
    f = ca.Function("f", [a, b], [a - b])
    inputs = [np.array([[1.0], [1.0]]), np.array([[1.0 - 1e-9], [3.0]])]
    want = _runtime._reference(f, inputs)
    got = _runtime._ill_conditioned(np.random.default_rng(0), f, inputs, want)
    assert got.tolist() == [True, False]
